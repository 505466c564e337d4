"""Probe: what does a trained policy do over whole episodes? Tilt over time, speed, reward.

Restores the latest checkpoint of a `hebijax.train` workdir (`hebijax.render.restore_run`) and
runs one lane's policy for `--task` from `--episodes` reset keys, as the actor acts (sampled,
a = clip(mu + sigma eps, -1, 1)) and as its mean (a = clip(mu, -1, 1)). Each 400-step sequence is
scored by the protocol's own code (`tasks.sequence_stats`, `tasks.success`), and the tilt is
looked at over time: how many steps exceed the 0.4 rad bound (|roll| or |pitch|), when the
first excess comes, and the 50th/90th percentile of max(|roll|, |pitch|) per step. It tells a
gait that passes but for a brief stumble from one that walks tilted throughout. The last
column is the mean per step of each of the task's reward terms (`report.reward_terms_of`):
beside the true vx it shows what the reward's own velocity estimate paid.

Usage:
    python benchmarks/policy_probe.py /tmp/runs/cpu_d4_walk --task walk_forward --episodes 4
"""

from __future__ import annotations

import numpy as np

TILT_BOUND = 0.4  # rad, hebijax.tasks.THRESHOLDS["max_abs_roll_pitch"]


def tilt_profile(roll: np.ndarray, pitch: np.ndarray, bound: float = TILT_BOUND) -> dict:
    """roll, pitch [T] rad -> share of steps with |roll| or |pitch| > bound, the first such step
    (-1 if none), and the 50th / 90th percentile of max(|roll|, |pitch|) per step."""
    tilt = np.maximum(np.abs(roll), np.abs(pitch))  # [T]
    over = np.flatnonzero(tilt > bound)
    return {
        "share_over": float(len(over) / len(tilt)),
        "first_over": int(over[0]) if len(over) else -1,
        "p50": float(np.percentile(tilt, 50)),
        "p90": float(np.percentile(tilt, 90)),
    }


def episode_fn(exp, task: str, lane: int, sample: bool):
    """Jitted fn(policy params, key) -> (privileged info {name: [T]}, reward [T] of `task`,
    reward terms {name: [T]} of `rewards.reward_terms`) for one episode
    (`env_fns.episode_steps` control steps) from `env_fns.reset`."""
    from hebijax import render

    def record(obs, env_state, reward, info):
        privileged = {n[len("privileged/") :]: v for n, v in info.items() if "privileged/" in n}
        terms = {n[len("reward/") :]: v for n, v in info.items() if n.startswith("reward/")}
        return privileged, reward, terms

    fn = render.policy_rollout_fn(exp, task, exp.env_fns.episode_steps, lane, sample, record)
    return lambda params, key: fn(params, key)[0]


def term_means(terms: dict, names, start: int, stop: int) -> dict[str, float]:
    """Mean over steps [start, stop) of each reward term in `names` ([T] arrays in `terms`)."""
    return {n: float(np.mean(np.asarray(terms[n])[start:stop])) for n in names}


def sequence_rows(
    privileged: dict, reward: np.ndarray, task: str, creature: str, seq: int, terms=None
):
    """Per-sequence dicts (protocol stats, success, the tilt profile and, given `terms`, the
    mean of each reward term of `task`: what the reward's own estimates paid) of one episode."""
    from hebijax import report, tasks

    rows = []
    for s in range(0, len(reward) - seq + 1, seq):
        part = {n: np.asarray(v[s : s + seq]) for n, v in privileged.items()}
        stats = tasks.sequence_stats(part, reward[s : s + seq])
        paid = term_means(terms, report.reward_terms_of(task), s, s + seq) if terms else {}
        rows.append(
            {
                "sequence": s // seq + 1,
                "vx": float(stats.mean_vx),
                "vy": float(stats.mean_vy),
                "yaw_rate": float(stats.mean_yaw_rate),
                "max_roll": float(stats.max_abs_roll),
                "max_pitch": float(stats.max_abs_pitch),
                "reward": float(stats.reward_sum),
                "success": bool(tasks.success(task, stats, creature)),
                "terms": paid,
            }
            | tilt_profile(part["roll"], part["pitch"])
        )
    return rows


def table_row(mode: str, episode: int, r: dict) -> str:
    return (
        f"| {mode} | {episode} | {r['sequence']} | {r['vx']:.3f} | {r['vy']:+.3f} | "
        f"{r['yaw_rate']:+.3f} | {r['max_roll']:.2f} | {r['max_pitch']:.2f} | "
        f"{r['share_over']:.1%} | {r['first_over']} | {r['p50']:.2f} / {r['p90']:.2f} | "
        f"{r['reward']:.1f} | {r['success']} | "
        + ", ".join(f"{n} {v:+.3f}" for n, v in r.get("terms", {}).items())
        + " |"
    )


HEAD = (
    "| policy | episode | seq. | vx (m/s) | vy | yaw rate (rad/s) | max abs roll | max abs pitch "
    "| steps over 0.4 | first over | tilt p50 / p90 | return | success | reward terms, mean "
    "per step |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
)


def main(argv=None) -> None:
    import jax

    from hebijax import render

    args, exp, policy, _, lane = render.probe_lane(
        argv, "policy_probe", __doc__.splitlines()[0], episodes=4
    )
    creature = render._read_config(args.workdir)["creature"]
    seq = exp.env_fns.sequence_steps
    print(HEAD)
    for mode in ("sampled", "mean"):
        fn = episode_fn(exp, args.task, lane, sample=mode == "sampled")
        for episode in range(args.episodes):
            privileged, reward, terms = jax.device_get(fn(policy, jax.random.key(episode)))
            rows = sequence_rows(privileged, np.asarray(reward), args.task, creature, seq, terms)
            for r in rows:
                print(table_row(mode, episode, r), flush=True)


if __name__ == "__main__":
    main()
