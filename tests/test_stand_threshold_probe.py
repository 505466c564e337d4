"""benchmarks/stand_threshold_probe.py: the StandUpright threshold under other readings of its
two assumed bounds (hand-made records, hand-counted windows)."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))
import stand_threshold_probe as probe  # noqa: E402

from hebijax.evaluate import SequenceRecord  # noqa: E402


def _rec(episode, speed, reward, tilt=0.1):
    return SequenceRecord(episode, 0, "stand_upright", reward, False, speed, tilt)


def test_each_reading_of_the_bounds_gives_its_own_threshold():
    """20 episodes of 400 steps. Episodes 1-5: still (0.03 m/s) but a low return (120 = 0.3 per
    step); 6-10: swaying (0.07 m/s) with 320 (0.8 per step); 11-20: still with 240 (0.6 per
    step), tilted past 0.4 rad in episodes 11-12."""
    recs = [_rec(e, 0.03, 120.0) for e in range(1, 6)]
    recs += [_rec(e, 0.07, 320.0) for e in range(6, 11)]
    recs += [_rec(e, 0.03, 240.0, tilt=0.5 if e <= 12 else 0.1) for e in range(11, 21)]
    # ours (v <= 0.05, r >= 0.5): passes 13-20, so the window reaches 5 of 10 at episode 17.
    # v <= 0.10, r >= 0.5: passes 6-10 -> 5 of the last 10 at episode 10.
    # r >= 0.5 only: the same as v <= 0.10 here -> 10.
    # v <= 0.05, r >= 0.75: no sequence both still and at 0.8 -> not reached.
    assert probe.lane_thresholds(recs, 400) == [17, 10, 10, None]


def test_the_level_bound_applies_to_every_reading():
    tilted = [_rec(e, 0.0, 400.0, tilt=0.41) for e in range(1, 11)]
    assert probe.lane_thresholds(tilted, 400) == [None] * len(probe.READINGS)
