"""benchmarks/support_probe.py: the static-support geometry, by hand."""

import importlib.util
import pathlib

import numpy as np

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "support_probe.py"
_SPEC = importlib.util.spec_from_file_location("support_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)

# A right triangle with legs 1 m along x and y.
TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


def test_inside_with_distance_to_nearest_edge():
    inside, margin = probe.support_margin(np.array([0.2, 0.1]), TRIANGLE)
    assert inside and np.isclose(margin, 0.1)  # 0.1 m above the x axis edge


def test_outside_past_the_hypotenuse():
    inside, margin = probe.support_margin(np.array([0.6, 0.6]), TRIANGLE)
    # distance to x + y = 1 is |0.6 + 0.6 - 1| / sqrt(2)
    assert not inside and np.isclose(margin, 0.2 / np.sqrt(2))


def test_vertex_order_does_not_change_the_answer():
    shuffled = probe.convex_order(TRIANGLE[[2, 0, 1]])
    square = probe.convex_order(np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    assert probe.support_margin(np.array([0.2, 0.1]), shuffled)[0]
    inside, margin = probe.support_margin(np.array([0.5, 0.25]), square)
    assert inside and np.isclose(margin, 0.25)
