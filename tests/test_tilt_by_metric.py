"""benchmarks/tilt_by_metric.py: binning first sequences by metric, by hand."""

import importlib.util
import pathlib

import pytest

from hebijax.evaluate import SequenceRecord

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "tilt_by_metric.py"
_SPEC = importlib.util.spec_from_file_location("tilt_by_metric", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)


def test_bins_leave_out_falls_and_count_level_and_passed():
    R = SequenceRecord
    records = [
        R(1, 0, "walk_forward", 40.0, False, 0.05, 0.3),  # slow, level
        R(2, 0, "walk_forward", 60.0, False, 0.12, 0.6),  # fast, tilted
        R(3, 0, "walk_forward", 70.0, False, 0.14, 0.5),  # fast, tilted
        R(4, 0, "walk_forward", 90.0, True, 0.25, 0.35),  # faster, level, passed
        R(5, 0, "walk_forward", 20.0, False, 0.2, 1.3),  # a fall: left out
        R(6, 0, "walk_forward", 20.0, False, 0.2, None),  # no tilt recorded: left out
    ]
    rows = probe.tilt_by_metric(records, [0.0, 0.1, 0.2, 0.3])
    assert [r["n"] for r in rows] == [1, 2, 1]
    assert rows[1]["median_tilt"] == pytest.approx(0.55)  # median of 0.6 and 0.5
    assert (rows[1]["min_tilt"], rows[1]["max_tilt"]) == (0.5, 0.6)
    assert [r["level"] for r in rows] == [1, 0, 1]
    assert [r["passed"] for r in rows] == [0, 0, 1]


def test_an_empty_bin_has_no_tilt():
    rows = probe.tilt_by_metric([], [0.0, 0.1])
    assert rows == [
        {
            "lo": 0.0,
            "hi": 0.1,
            "n": 0,
            "median_tilt": None,
            "min_tilt": None,
            "max_tilt": None,
            "level": 0,
            "passed": 0,
        }
    ]
