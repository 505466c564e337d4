"""benchmarks/learner_trace.py: arguments, and a tiny CPU run (no GPU plane: wall time only)."""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))

import learner_trace as lt  # noqa: E402


def test_parse_defaults_are_a_daisy4_lane_and_bad_counts_are_refused():
    args = lt.parse([])
    assert (args.obs_dim, args.act_dim, args.tasks, args.lanes) == (166, 12, 1, [1, 3])
    for bad in (["--updates", "0"], ["--reps", "0"]):
        with pytest.raises(SystemExit):
            lt.parse(bad)


def test_tiny_cpu_run_reports_wall_time_only(capsys):
    lt.main(["--lanes", "1", "--tiny", "--updates", "1", "--reps", "1", "--no-write"])
    out, err = capsys.readouterr()
    assert "no /device:GPU plane" in err
    row = next(line for line in out.splitlines() if line.startswith("| 1 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert float(cells[1]) > 0 and cells[2:] == [""] * 5  # wall ms, then the trace's columns
