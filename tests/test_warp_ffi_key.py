"""benchmarks/warp_ffi_key.py: array arguments counted and per-step sums by hand."""

import pathlib
import sys

import pytest

from hebijax import creatures

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))
import warp_ffi_key as wk  # noqa: E402


class _Array:  # an annotation whose name says "array", as wp.array2d[...] does
    def __repr__(self):
        return "wp.array2d[float]"


def test_array_args_counts_array_annotations_only():
    def shim(nworld: int, qpos: _Array(), qvel: _Array(), nbody: int, ctrl: _Array()):
        pass

    assert wk.array_args(shim) == 3


def test_rows_sum_calls_per_control_step_by_hand():
    counts = {"_step_shim": 500, "_forward_shim": 490, "_kinematics_shim": 30, "_com_pos_shim": 10}
    cost = {
        "_step_shim": 50.0,
        "_forward_shim": 49.0,
        "_kinematics_shim": 3.0,
        "_com_pos_shim": 1.0,
    }
    table, now, before = wk.rows(counts, cost)
    assert now == 10 * 50 + 3 + 1  # ten steps, the refresh's kinematics and com_pos
    assert before == 10 * 50 + 49  # ten steps and a whole forward
    assert table[0] == ["_step_shim", 500, 50.0, 10, 10]


def test_reps_below_one_batch_is_refused():
    with pytest.raises(SystemExit):
        wk.parse(["--reps", "50"])


@pytest.mark.skipif(not creatures.warp_installed(), reason="warp-lang not installed")
def test_mjx_warp_step_passes_hundreds_of_arrays_and_the_key_is_timed():
    counts = wk.shim_array_counts()
    assert counts["_step_shim"] > 10 * counts["_kinematics_shim"] > 0
    assert wk.key_cost_us(counts["_kinematics_shim"], reps=100) > 0
