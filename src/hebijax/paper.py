"""The seed paper's reported numbers (Hafner et al., CoRL 2020), the reference nobody here wrote.

Episodes are interaction episodes of 20 s (800 x 25 ms). "<20" in the paper is stored as
``(None, 20)``: an upper bound, compared as "reached within 20". "N/A" is absent. Multi-task totals
count all episodes of the run (all tasks learned), as the paper's appendix states.
"""

from __future__ import annotations

# Table 1: single-task episodes to threshold, and final WalkForward velocity (m/s).
# Each entry: task -> episodes (int) or the string "<20".
TABLE1: dict[str, dict[str, int | str]] = {
    "daisy6": {
        "stand_upright": "<20",
        "lift_foot_1": 60,
        "turn_left": 120,
        "walk_left": 180,
        "walk_forward": 170,
    },
    "daisy4": {
        "stand_upright": "<20",
        "lift_foot_1": 50,
        "turn_left": 90,
        "walk_left": 150,
        "walk_forward": 160,
    },
    "dog": {
        "stand_upright": 30,
        "lift_foot_1": 50,
        "turn_left": 210,
        "walk_left": 520,
        "walk_forward": 310,
    },
    "daisy3": {"stand_upright": "<20", "turn_left": 420, "walk_left": 250, "walk_forward": 240},
    "florence": {
        "stand_upright": 650,
        "lift_foot_1": 1000,
        "turn_left": 1100,
        "walk_left": 1340,
        "walk_forward": 1200,
    },
    "flori": {
        "stand_upright": 710,
        "lift_foot_1": 1000,
        "turn_left": 1220,
        "walk_left": 1220,
        "walk_forward": 1120,
    },
    "flori_arms": {
        "stand_upright": 700,
        "lift_foot_1": 320,
        "turn_left": 1400,
        "walk_left": 1210,
        "walk_forward": 1100,
    },
}
TABLE1_WALK_FORWARD_VELOCITY: dict[str, float] = {
    "daisy6": 0.59,
    "daisy4": 0.62,
    "dog": 0.70,
    "daisy3": 0.01,
    "florence": 1.20,
    "flori": 1.45,
    "flori_arms": 1.44,
}

# Section 4.2: multi-task (SAC-U over walk_forward, walk_backward, stand_upright), total episodes,
# and the single-task sum for the same three skills. Only these pairs are printed in the paper.
MULTI_TASK_TOTAL: dict[str, int] = {"daisy6": 300, "florence": 1590}
SINGLE_TASK_SUM: dict[str, int] = {"daisy6": 360, "florence": 3050}

# Table 2: ReachTarget (sparse), episodes. The baseline failed within 20k episodes (">20k").
REACH_TARGET: dict[str, dict[str, int | str]] = {
    "daisy6": {"baseline": ">20000", "sac_q": 840},
    "daisy4": {"baseline": ">20000", "sac_q": 800},
    "florence": {"baseline": ">20000", "sac_q": 2000},
}

# Appendix, uneven terrain: the largest pedestal height h_max (cm) that WalkForward still handles.
TERRAIN_H_MAX_CM: dict[str, float] = {"florence": 1.0, "flori": 1.0, "daisy4": 4.0, "daisy6": 20.0}

# Real robot (Daisy4), section 5: walk_forward 130 episodes at ~0.3 m/s; 6-task SAC-U in 225.
REAL_ROBOT: dict[str, int | float] = {
    "walk_forward_episodes": 130,
    "walk_forward_velocity": 0.3,
    "multi_task_episodes": 225,
    "single_task_sum_episodes": 460,
}


def paper_episodes(creature: str, task: str) -> int | str | None:
    """Table 1's entry for (creature, task), or None where the paper has none."""
    return TABLE1.get(creature, {}).get(task)


def paper_upper_bound(value: int | str | None) -> float | None:
    """A numeric value for ratios: "<20" -> 20 (an upper bound), ">20000" -> 20000, None -> None."""
    if value is None:
        return None
    if isinstance(value, str):
        return float(value.lstrip("<>"))
    return float(value)
