"""Probe: does a trained policy chatter, and is that what makes a standing robot rock?

Restores a `hebijax.train` checkpoint (`hebijax.render.probe_lane`) and runs one lane's policy
for `--task` from `--episodes` reset keys, as the actor acts (sampled) and as its mean. Per
400-step sequence, after the first second (the move from the default pose), it prints the
torso's mean |v_xy| (what the stand criterion bounds) and its net drift |mean v_xy| (a robot
that rocks in place has a large first and a small second), the return, and how the policy's
mean action mu moves: the share of saturated means (|mu| > 0.95), sign flips of more than 1
between consecutive steps per joint per second (a bang-bang switch), and the mean |mu_{t+1} -
mu_t| (the learner's `mean_action_change`, there on replayed states). Finding 11 of
`docs/results/README.md`.

Usage:
    python benchmarks/chatter_probe.py /tmp/runs/cpu_d6_u4 --task stand_upright --episodes 3
"""

from __future__ import annotations

import numpy as np

SATURATED = 0.95  # hebijax.sacx.losses.SATURATED_MEAN
FLIP = 1.0  # a change of the mean by more than this, with a change of sign, is a flip


def chatter_stats(mu: np.ndarray, vx: np.ndarray, vy: np.ndarray, steps_per_s: float) -> dict:
    """mu [T, A] mean actions, vx, vy [T] torso velocity (m/s) of one stretch of steps -> mean
    |v_xy|, drift |mean v_xy|, saturated share, flips per joint per second, mean |d mu|."""
    d = np.diff(mu, axis=0)  # [T-1, A]
    flips = (np.sign(mu[1:]) != np.sign(mu[:-1])) & (np.abs(d) > FLIP)
    seconds = (len(mu) - 1) / steps_per_s
    return {
        "speed": float(np.mean(np.hypot(vx, vy))),
        "drift": float(np.hypot(np.mean(vx), np.mean(vy))),
        "saturated": float(np.mean(np.abs(mu) > SATURATED)),
        "flips_per_joint_s": float(flips.sum() / seconds / mu.shape[1]),
        "mean_abs_change": float(np.mean(np.abs(d))),
    }


def episode_fn(exp, task: str, lane: int, sample: bool):
    """fn(params, key) -> (mu [T, A] the mean action of each step's observation, vx [T], vy [T],
    reward [T]) for one episode of lane `lane`'s policy."""
    import jax

    from hebijax import render
    from hebijax.sacx import agent

    k = exp.lane_tasks(lane).index(task)
    nets = agent.build(exp.agent_config, exp.env_fns).nets
    record = lambda obs, s, reward, info: (
        obs,
        info["privileged/vx"],
        info["privileged/vy"],
        reward,
    )
    fn = render.policy_rollout_fn(exp, task, exp.env_fns.episode_steps, lane, sample, record)
    mean_of = jax.jit(lambda params, obs: nets.policy_apply(params, obs)[0][:, k])  # [T, A]

    def run(params, key):
        (obs, vx, vy, reward), _ = fn(params, key)
        return mean_of(params, obs), vx, vy, reward

    return run


HEAD = (
    "| policy | episode | seq. | mean abs v_xy (m/s) | drift (m/s) | return | saturated "
    "| flips per joint per s | mean abs d mu |\n|---|---|---|---|---|---|---|---|---|"
)


def main(argv=None) -> None:
    import jax

    from hebijax import render

    args, exp, policy, _, lane = render.probe_lane(
        argv, "chatter_probe", __doc__.splitlines()[0], episodes=3
    )
    seq = exp.env_fns.sequence_steps
    per_s = 1.0 / exp.env_config.control_dt
    skip = int(round(per_s))  # the first second of each sequence
    print(HEAD)
    for mode in ("sampled", "mean"):
        fn = episode_fn(exp, args.task, lane, sample=mode == "sampled")
        for episode in range(args.episodes):
            mu, vx, vy, reward = map(
                np.asarray, jax.device_get(fn(policy, jax.random.key(episode)))
            )
            for s in range(0, len(reward) - seq + 1, seq):
                part = slice(s + skip, s + seq)
                st = chatter_stats(mu[part], vx[part], vy[part], per_s)
                print(
                    f"| {mode} | {episode} | {s // seq + 1} | {st['speed']:.3f} | "
                    f"{st['drift']:.3f} | {reward[s : s + seq].sum():.1f} | {st['saturated']:.2f} "
                    f"| {st['flips_per_joint_s']:.2f} | {st['mean_abs_change']:.3f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
