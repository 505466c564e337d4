"""The evaluation protocol on hand-made sequence records with known answers."""

import json

import pytest

from hebijax import evaluate
from hebijax.evaluate import SequenceRecord


def _single_task(successes, task="walk_forward", metric=0.2):
    """One sequence-0 record per episode (single-task run: every episode starts with the task)."""
    return [
        SequenceRecord(e + 1, 0, task, reward=float(e), success=s, metric=metric)
        for e, s in enumerate(successes)
    ]


def test_threshold_is_first_window_meeting_rate():
    # Episodes 1-7 fail, 8-20 pass. Window 10, rate 0.5: the window ending at episode e holds
    # e-7 passes among episodes e-9..e, so e-7 >= 5 first at e = 12.
    recs = _single_task([False] * 7 + [True] * 13)
    assert evaluate.episodes_to_threshold(recs, window=10, success_rate=0.5) == 12
    # Rate 1.0 needs episodes 8..17 all passing: first at e = 17.
    assert evaluate.episodes_to_threshold(recs, window=10, success_rate=1.0) == 17


def test_threshold_not_reached_and_too_short():
    assert evaluate.episodes_to_threshold(_single_task([True] * 9), window=10) is None
    assert evaluate.episodes_to_threshold(_single_task([False] * 30), window=10) is None
    # With passes from the start, the earliest possible answer is the 10th episode.
    assert evaluate.episodes_to_threshold(_single_task([True] * 30), window=10) == 10


def test_only_first_sequences_of_that_task_count():
    # Multi-task lane: task A runs first in odd episodes, B in even; second sequences never count.
    recs = []
    for e in range(1, 41):
        first, second = ("A", "B") if e % 2 else ("B", "A")
        recs.append(SequenceRecord(e, 0, first, 1.0, first == "A", 0.0))
        recs.append(SequenceRecord(e, 1, second, 5.0, True, 0.0))
    res = evaluate.lane_results(recs, ["A", "B"], window=10, success_rate=0.5)
    # A: first sequences in episodes 1,3,...,19 (10th is episode 19), all passing -> 19.
    assert res["tasks"]["A"]["episodes_to_threshold"] == 19
    assert res["tasks"]["A"]["num_first_sequences"] == 20
    # B's first sequences always fail (its passing second sequences are ignored).
    assert res["tasks"]["B"]["episodes_to_threshold"] is None
    assert res["all_tasks_episodes"] is None
    assert res["tasks"]["A"]["final_reward"] == 1.0
    assert res["num_episodes"] == 40


def test_all_tasks_is_the_slowest_task():
    recs = [SequenceRecord(e, 0, "A" if e % 2 else "B", 0.0, True, 0.0) for e in range(1, 61)]
    res = evaluate.lane_results(recs, ["A", "B"])
    # A: 10th odd episode = 19; B: 10th even episode = 20 -> all tasks at 20.
    assert res["tasks"]["A"]["episodes_to_threshold"] == 19
    assert res["tasks"]["B"]["episodes_to_threshold"] == 20
    assert res["all_tasks_episodes"] == 20


def test_final_metric_is_mean_of_last_window():
    recs = [SequenceRecord(e, 0, "walk_forward", 0.0, True, metric=e / 100) for e in range(1, 21)]
    res = evaluate.task_result(recs, "walk_forward", window=10)
    # mean of 0.11 .. 0.20 = 0.155
    assert res.final_metric == pytest.approx(0.155)
    assert res.final_success_rate == 1.0


def test_aggregate_over_seeds(tmp_path):
    lanes = [
        evaluate.lane_results(_single_task([True] * 20), ["walk_forward"]),
        evaluate.lane_results(_single_task([False] * 5 + [True] * 15), ["walk_forward"]),
    ]
    agg = evaluate.aggregate_seeds(lanes)
    # Seed 0 passes from the start: reached at episode 10. Seed 1 fails episodes 1-5; the window
    # of episodes 1..10 holds 5 passes (6..10), rate 0.5: also reached at 10.
    assert agg["tasks"]["walk_forward"]["episodes_per_seed"] == [10, 10]
    assert agg["tasks"]["walk_forward"]["episodes_to_threshold"] == 10.0
    lanes.append(evaluate.lane_results(_single_task([False] * 20), ["walk_forward"]))
    agg = evaluate.aggregate_seeds(lanes)
    assert agg["tasks"]["walk_forward"]["episodes_to_threshold"] is None
    assert agg["tasks"]["walk_forward"]["seeds_reached"] == 2
    out = evaluate.write_results(tmp_path / "results.json", lanes, {"creature": "daisy4"})
    assert json.loads((tmp_path / "results.json").read_text()) == json.loads(json.dumps(out))


@pytest.mark.parametrize("window,rate", [(0, 0.5), (10, 0.0), (10, 1.5)])
def test_bad_protocol_arguments_name_the_field(window, rate):
    with pytest.raises(ValueError, match="eval\\."):
        evaluate.episodes_to_threshold(_single_task([True] * 20), window=window, success_rate=rate)


def test_first_sequence_strip_hand():
    R = SequenceRecord
    records = [
        R(2, 0, "stand_upright", 40.6, False, 0.0, 1.6),  # a fall
        R(1, 0, "stand_upright", 341.5, True, 0.0, 0.1),  # out of order on purpose
        R(1, 1, "stand_upright", 99.0, False, 0.0, 2.0),  # second sequences are left out
        R(3, 0, "lift_foot_1", 9.2, False, 0.0, None),  # an old record without tilt
        R(4, 0, "lift_foot_1", 300.0, True, 0.0, 1.2),  # a pass that fell (tilt > 1 rad)
    ]
    strip = evaluate.first_sequence_strip(records)
    assert strip == "[stand_upright] 342* 41F [lift_foot_1] 9 300*F"


def test_episodes_cli_prints_each_lane_with_its_arm(tmp_path, capsys):
    seq = {"task": "lift_foot_1", "reward": 12.0, "success": False, "metric": 0.0}
    rows = [
        {"lane": lane, "episode": 1, "sequences": [seq | {"max_abs_roll_pitch": tilt}]}
        for lane, tilt in [(0, 0.1), (1, 1.5)]
    ]
    (tmp_path / "episodes.jsonl").write_text("\n".join(json.dumps(r) for r in rows))
    meta = {"meta": {"lane_arms": ["base", "guard"]}}
    (tmp_path / "results.json").write_text(json.dumps(meta))
    assert evaluate.main(["--episodes", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1:] == ["lane 0 (base): [lift_foot_1] 12", "lane 1 (guard): [lift_foot_1] 12F"]
    with pytest.raises(SystemExit):
        evaluate.main(["--episodes", str(tmp_path / "missing")])


@pytest.mark.parametrize(
    ("record", "mode"),
    [
        # (episode, sequence, task, return of 400 steps, success, metric, max tilt)
        ((1, 0, "walk_forward", 90.0, True, 0.15, 0.3), "passed"),
        ((1, 0, "walk_forward", 90.0, False, 0.15, 0.55), "tilted"),  # fast, rolled past 0.4
        ((1, 0, "walk_forward", 40.0, False, 0.04, 0.2), "short"),
        ((1, 0, "walk_forward", 40.0, False, 0.04, 0.4001), "short_tilted"),
        ((1, 0, "walk_forward", 90.0, False, 0.15, 1.01), "fell"),  # a fall whatever its speed
        ((1, 0, "walk_forward", 90.0, False, 0.15, 1.0), "tilted"),  # 1.0 rad is not a fall
        ((1, 0, "turn_left", 10.0, False, 0.01, None), "unrecorded"),
        # StandUpright's criterion needs a mean reward of 0.5 per step: 160/400 = 0.4 misses
        # it though the robot is still (metric 0.01 m/s), 240/400 = 0.6 meets it.
        ((1, 0, "stand_upright", 160.0, False, 0.01, 0.5), "short_tilted"),
        ((1, 0, "stand_upright", 240.0, False, 0.01, 0.5), "tilted"),
        ((1, 0, "lift_foot_4", 300.0, False, 0.03, 0.45), "tilted"),
    ],
)
def test_failure_mode_hand(record, mode):
    assert evaluate.failure_mode(SequenceRecord(*record), sequence_steps=400) == mode


def test_failure_counts_has_every_mode():
    R = SequenceRecord
    records = [R(e, 0, "walk_forward", 0.0, False, 0.0, 0.1) for e in range(1, 4)]
    records.append(R(4, 0, "walk_forward", 0.0, False, 0.0, 1.5))
    counts = evaluate.failure_counts(records, sequence_steps=400)
    assert counts == {
        "passed": 0,
        "tilted": 0,
        "short": 3,
        "short_tilted": 0,
        "fell": 1,
        "unrecorded": 0,
    }


def test_stand_reward_bound_rescoring_hand():
    # 400-step sequences, bound 0.5 per step = 200: a stand that passed with 150 fails now, one
    # with 250 still passes; other tasks (any lift foot, walk) keep their success.
    R = SequenceRecord
    records = [
        R(1, 0, "stand_upright", 150.0, True, 0.01, 0.1),
        R(2, 0, "stand_upright", 250.0, True, 0.01, 0.1),
        R(3, 0, "stand_upright", 250.0, False, 0.2, 0.1),
        R(4, 0, "lift_foot_3", 20.0, True, 0.02, 0.1),
        R(5, 0, "walk_forward", 30.0, True, 0.12, 0.1),
    ]
    rescored = evaluate.apply_stand_reward_bound(records, sequence_steps=400)
    assert [r.success for r in rescored] == [False, True, False, True, True]
