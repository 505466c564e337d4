"""notebooks/creature_results.ipynb: stored stripped and valid; it runs (nbmake) on a tiny run."""

import ast
import os
import pathlib
import subprocess
import sys

import nbformat

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "notebooks" / "creature_results.ipynb"


def _code_cells():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    return nb, [c for c in nb.cells if c.cell_type == "code"]


def test_notebook_is_valid_and_stripped():
    nb, cells = _code_cells()
    nbformat.validate(nb)
    assert nb.nbformat == 4 and nb.metadata.kernelspec.name == "python3"
    for cell in cells:
        assert cell.outputs == [], cell.source
        assert cell.execution_count is None, cell.source


def test_notebook_has_a_parameters_cell_and_no_library_code():
    _, cells = _code_cells()
    params = cells[0]
    assert params.metadata.get("tags") == ["parameters"]
    assigned = {
        node.targets[0].id: ast.literal_eval(node.value)
        for node in ast.parse(params.source).body
        if isinstance(node, ast.Assign)
    }
    assert {"creature": "daisy4", "runs_dir": None, "task": None}.items() <= assigned.items()
    imported = set()
    for cell in cells:
        for node in ast.walk(ast.parse(cell.source)):
            assert not isinstance(node, ast.FunctionDef | ast.ClassDef | ast.Lambda), cell.source
            if isinstance(node, ast.Import):
                imported |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                imported.add(node.module)
    assert imported == {"os", "IPython.display", "hebijax"}


def test_notebook_runs_on_a_tiny_run(tiny_run):
    env = dict(
        os.environ,
        HEBIJAX_RUNS_DIR=str(tiny_run.parent),
        MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
        JAX_PLATFORMS="cpu",
        JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS="0.5",
        # conftest's precision: same compile options, so the kernel reuses test_render's cache.
        JAX_DEFAULT_MATMUL_PRECISION="highest",
    )
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts="]
    cmd += ["--nbmake", "--nbmake-timeout=300", str(NOTEBOOK)]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=420)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "1 passed" in proc.stdout
    # The rollout cell rendered lane 0's stand_upright policy into the run's videos/ folder.
    video = tiny_run / "videos" / "stand_upright_lane0.mp4"
    frames = tiny_run / "videos" / "stand_upright_lane0_frames"
    if video.is_file():
        import imageio_ffmpeg

        assert imageio_ffmpeg.count_frames_and_secs(str(video))[0] == 20  # one tiny episode
    else:
        assert len(list(frames.glob("frame_*.png"))) == 20
    # nbmake ran a copy: the stored notebook keeps no outputs.
    test_notebook_is_valid_and_stripped()
