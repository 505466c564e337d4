"""benchmarks/pose_probe.py: action offsets, tilt and floor contacts, by hand."""

import importlib.util
import pathlib

import mujoco
import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "pose_probe.py"
_SPEC = importlib.util.spec_from_file_location("pose_probe", _PATH)
probe = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(probe)

NAMES = ("lf_hip", "lf_knee", "rf_hip", "rf_knee")
DEFAULT = (0.7, 1.4, -0.7, -1.4)  # right leg mirrored
LOW, HIGH = (-0.6,) * 4, (0.6,) * 4


def test_parse_offsets_and_its_error():
    assert probe.parse_offsets(["knee=-0.3", "lf_hip=0.1"]) == {"knee": -0.3, "lf_hip": 0.1}
    for bad in ["knee", "knee=x", "=0.3"]:
        with pytest.raises(ValueError, match="KIND=RAD"):
            probe.parse_offsets([bad])


def test_offsets_are_mirror_signed_and_clipped():
    # knee -0.3 straightens both knees: +(-0.3) on the left, -(-0.3) on the right.
    a = probe.action_for(NAMES, DEFAULT, LOW, HIGH, {"knee": -0.3})
    np.testing.assert_allclose(a, [0.0, -0.3, 0.0, 0.3], atol=1e-7)
    # A joint's own key wins over its kind's; 0.9 clips to the 0.6 bound.
    a = probe.action_for(NAMES, DEFAULT, LOW, HIGH, {"hip": 0.9, "rf_hip": 0.2})
    np.testing.assert_allclose(a, [0.6, 0.0, -0.2, 0.0], atol=1e-7)


def test_unknown_key_names_the_allowed_ones():
    with pytest.raises(ValueError, match=r"\['ankle'\].*'knee'.*'lf_hip'"):
        probe.action_for(NAMES, DEFAULT, LOW, HIGH, {"ankle": 0.1})


# A 0.3 m capsule (radius 0.02) lying on the floor along x, a "foot point" at its +x end.
_SHIN = """
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="shin" pos="0 0 0.0199">
      <freejoint/>
      <geom type="capsule" fromto="-0.15 0 0 0.15 0 0" size="0.02"/>
      <site name="foot" pos="0.15 0 0"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_floor_contacts_away_from_the_feet_are_listed():
    m = mujoco.MjModel.from_xml_string(_SHIN)
    qpos = m.qpos0.copy()
    # Both capsule ends touch; the +x end is the foot's (0.02 m away), the -x end is 0.30 m away.
    assert probe.floor_contacts(m, qpos, [[0]]) == ["shin (-0.00 m)"]
    assert probe.floor_contacts(m, qpos, [[0]], near=0.5) == []


def test_parse_offsets_as_ranges():
    assert probe.parse_offsets(["knee=0.6", "hip=0.3"], "--range") == {"knee": 0.6, "hip": 0.3}
    import pytest

    with pytest.raises(ValueError, match="--range 'knee': expected KIND=RAD"):
        probe.parse_offsets(["knee"], "--range")


def test_parse_ranges_one_or_straighten_fold():
    import pytest

    got = probe.parse_ranges(["knee=0.6", "hip=0.2:0.5"])
    assert got == {"knee": 0.6, "hip": (0.2, 0.5)}
    assert probe.range_label(got) == " knee ±0.6 hip 0.2:0.5"
    for bad in ("knee", "knee=a", "knee=0.1:0.2:0.3"):
        with pytest.raises(ValueError, match="--range=.*expected KIND=RAD or KIND=STRAIGHTEN:FOLD"):
            probe.parse_ranges([bad])


def test_range_argument_repeats_into_parse_ranges():
    import argparse

    p = argparse.ArgumentParser()
    probe.add_range_argument(p)
    assert p.parse_args([]).range == []
    args = p.parse_args(["--range", "knee=0.6", "--range", "hip=0.2:0.5"])
    assert probe.parse_ranges(args.range) == {"knee": 0.6, "hip": (0.2, 0.5)}
