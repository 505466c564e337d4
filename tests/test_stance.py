"""Every multi-legged creature stands on its feet at zero action under the HEBI actuator model.

Zero action holds the set-points at the default pose; the kit's soft position loops then sag
under the robot's weight. The stance must survive that sag for 10 s: level (tilt < 0.1 rad), on
its feet only (no shin, knee or torso on the floor), and thermally quiet. Daisy3 is left out on
purpose: it is Daisy4 minus a leg, so its centre of mass sits on the edge of its support triangle
and it settles onto its torso (the paper calls its kinematics "non-optimal, but still somehow
feasible"); the learner must push it up (docs/results/README.md, "The Dog's stance").
"""

import importlib.util
import pathlib

import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "pose_probe.py"
_SPEC = importlib.util.spec_from_file_location("pose_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)

# The Dog's stance is the one that failed before (docs/results/README.md), so it runs in CI.
CREATURES = [
    "dog",
    pytest.param("daisy4", marks=pytest.mark.slow),
    pytest.param("daisy6", marks=pytest.mark.slow),
]


@pytest.mark.parametrize("name", CREATURES)
def test_stands_on_its_feet_at_zero_action(name):
    r = probe.settle(name, {}, seconds=10.0)
    assert r["touching"] == [], r
    assert r["tilt"] < 0.1, r
    assert r["max_winding_temp"] < 60.0, r  # °C; the firmware's thermal limits are far above


_FALL = importlib.util.spec_from_file_location(
    "fall_probe", pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "fall_probe.py"
)
fall_probe = importlib.util.module_from_spec(_FALL)
_FALL.loader.exec_module(fall_probe)


@pytest.mark.slow
def test_dog_survives_slow_random_moves():
    """The Dog's knee range (0.2 rad toward straight, 0.6 toward folded) keeps slow,
    deliberate-looking random moves (noise std 0.65 held 1 s, 16 lanes x 10 s) from tipping it
    over: measured 0.00 of the lanes fallen (Daisy4: 0.19); ±0.3 knees gave 0.25, the old ±0.6
    knees 0.75, and 0.4 straight / 0.2 folded 0.69 (docs/results/README.md, "The Dog's knees",
    Finding 8)."""
    tilt, _ = fall_probe.rollout_tilts("dog", 16, 10.0, 0.65, 0, hold_s=1.0)  # [K, T], xy
    assert fall_probe.summarise(tilt, 0.025)["fallen"] <= 0.2
