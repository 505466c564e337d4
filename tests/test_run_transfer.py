"""benchmarks/gpu_run_out.sh, run_stage.sh and gpu_run_in.sh: a workdir goes out in calls of at
most four parts, is checked and re-cut into carry pieces here, and comes back in whole."""

import os
import pathlib
import subprocess

import pytest

BENCH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"


def _sh(script, *args, cwd, **env):
    out = subprocess.run(
        ["bash", str(BENCH / script), *map(str, args)],
        cwd=cwd,
        env={**os.environ, **{k: str(v) for k, v in env.items()}},
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def _tree(root: pathlib.Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def test_a_workdir_goes_out_in_parts_and_comes_back_bitwise(tmp_path):
    runs, run = tmp_path / "runs", tmp_path / "runs" / "walk"
    (run / "checkpoints" / "12").mkdir(parents=True)
    (run / "config.json").write_text('{"tasks": "walk_forward"}')
    (run / "checkpoints" / "12" / "state").write_bytes(os.urandom(300_000))  # 5 parts of 64 KiB
    here = tmp_path / "here"
    here.mkdir()
    outs = []
    for k in (0, 1):
        out = tmp_path / f"out{k}"
        out.mkdir()
        said = _sh("gpu_run_out.sh", "walk", k, cwd=here, RUNS=runs, PACK=tmp_path / "p",
                   PART="64K", OUT=out)  # fmt: skip
        assert "5 parts" in said and "2 calls" in said
        outs.append(out)
    assert len(list(outs[0].glob("walk.part_*"))) == 4 and len(list(outs[1].glob("walk.part_*")))
    said = _sh("run_stage.sh", "walk", *outs, cwd=here, PIECE=100_000)
    pieces = sorted((here / ".runs" / "walk").glob("in*"))
    assert len(pieces) == 4 and "4 carry pieces" in said  # 300 kB archive in 100 kB pieces
    back = tmp_path / "back"
    for i, piece in enumerate(pieces):
        said = _sh("gpu_run_in.sh", piece, "walk", cwd=here, RUNS=back, STAGE=tmp_path / "s")
        assert ("unpacked" in said) == (i == len(pieces) - 1)
    assert _tree(back / "walk") == _tree(run)


def test_a_damaged_part_is_refused(tmp_path):
    runs = tmp_path / "runs"
    (runs / "walk").mkdir(parents=True)
    (runs / "walk" / "state").write_bytes(os.urandom(100_000))
    out = tmp_path / "out"
    out.mkdir()
    _sh("gpu_run_out.sh", "walk", 0, cwd=tmp_path, RUNS=runs, PACK=tmp_path / "p", PART="64K",
        OUT=out)  # fmt: skip
    part = sorted(out.glob("walk.part_*"))[0]
    part.write_bytes(b"x" + part.read_bytes()[1:])
    with pytest.raises(AssertionError):
        _sh("run_stage.sh", "walk", out, cwd=tmp_path)
