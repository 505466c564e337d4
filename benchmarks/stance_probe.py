"""Probe: what does the walk reward's velocity estimate pay for, step by step?

The walk rewards estimate the torso velocity from the stand foot: the lowest foot by forward
kinematics (in F_H) is assumed in contact and not slipping, and δT = -δf_a (paper appendix).
So the estimate is the torso's true velocity minus the world velocity of foot a: a foot that
slides, or one that is lowest while still in the air and moving backward, is paid as forward
speed. This probe runs one lane's policy from its latest checkpoint (as `policy_probe.py`) and
records per control step: the foot a the estimate uses, the truly lowest foot in the world,
the estimate (recovered from the logged reward term and rotation gate), the true torso speed
along v̂, and foot a's world velocity along the heading and height above its resting height in
the episode. Per sequence it prints how much of the estimate foot a's motion explains, and
whether that foot was down, lifted or switching. It also reads the same forward kinematics with
`env.stand_foot="lowest_over_step"` (the foot lowest throughout the step, rewards.py) and prints
what that reading would pay, on all steps and on the switch steps.

Usage:
    python benchmarks/stance_probe.py /tmp/runs/cpu_d4_walk_s1 --task walk_forward
"""

from __future__ import annotations

import numpy as np

# foot a counts as down within 5 mm above its resting height in the episode (the 10th percentile
# of its height, `actuator_probe.resting_height`: its lowest is a soft-contact spike under impact)
DOWN_MM = 5.0


def estimate_from_terms(term: np.ndarray, gate: np.ndarray) -> np.ndarray:
    """The ungated estimate v̂·v_xy [T] from r_torso = min(k·v, v) [T] and k [T] (k <= 1):
    v = r / k where r > 0 (and k > 0), else v = r."""
    term, gate = np.asarray(term, np.float64), np.asarray(gate, np.float64)
    positive = (term > 0) & (gate > 0)
    return np.where(positive, term / np.where(gate > 0, gate, 1.0), term)


def stance_summary(
    a_est: np.ndarray,
    a_true: np.ndarray,
    est_v: np.ndarray,
    true_v: np.ndarray,
    foot_v: np.ndarray,
    foot_h_mm: np.ndarray,
    over_step_v: np.ndarray,
    down_mm: float = DOWN_MM,
) -> dict:
    """Per-sequence summary of [T] series: a_est / a_true foot indices, the estimate and the
    true torso speed along v̂ (m/s), foot a's world velocity along the heading (m/s) and its
    height above its resting height (mm), and the "lowest_over_step" reading's estimate (m/s).
    est - true ≈ -foot_v (the estimate's premise: foot a does not move in the world)."""
    switched = np.r_[False, a_est[1:] != a_est[:-1]]
    down = foot_h_mm <= down_mm

    def mean(x, where=None):
        x = np.asarray(x, np.float64)
        x = x if where is None else x[where]
        return float(x.mean()) if x.size else float("nan")

    return {
        "est_v": mean(est_v),
        "true_v": mean(true_v),
        "bias": mean(est_v - true_v),
        "minus_foot_v": mean(-foot_v),
        "share_not_lowest": mean(a_est != a_true),
        "share_switch": mean(switched),
        "share_down": mean(down),
        "bias_down_steady": mean(est_v - true_v, down & ~switched),
        "bias_switch": mean(est_v - true_v, switched),
        "bias_up": mean(est_v - true_v, ~down),
        "over_step_v": mean(over_step_v),
        "over_step_bias": mean(over_step_v - true_v),
        "over_step_bias_switch": mean(over_step_v - true_v, switched),
    }


def episode_fn(exp, task: str, lane: int, sample: bool):
    """Jitted fn(params, key) -> per-step series of one episode (see `stance_summary`)."""
    import jax
    import jax.numpy as jnp

    from hebijax import render, rewards, sensors, tasks
    from hebijax.sacx import agent

    spec = tasks.parse_task(task)
    if spec.kind != "walk":
        raise SystemExit(f"--task={task!r}: the stance probe is for walk tasks")
    way = task.removeprefix("walk_")
    k = exp.lane_tasks(lane).index(task)
    nets = agent.build(exp.agent_config, exp.env_fns).nets
    lay = sensors.layout(exp.creature)
    feet_ids = jnp.asarray(lay.foot_site_ids)  # [n, j]
    torso = lay.torso_site_id
    v_hat = jnp.asarray(spec.direction, jnp.float32)
    dt = exp.env_config.control_dt

    def world_feet(data):
        return data.site_xpos[feet_ids]  # [n, j, 3]

    def over_step_estimate(fk, fk_prev):  # v̂ · v_xy read with the "lowest_over_step" foot
        zero = jnp.zeros(())
        p = rewards.Proprio(zero, zero, jnp.zeros(3), fk, fk_prev, jnp.asarray(dt), jnp.zeros(2))
        return jnp.dot(v_hat, rewards.torso_velocity_xy(p.replace(stand_foot="lowest_over_step")))

    def run(params, key):
        reset_key, noise_key = jax.random.split(key)
        env_state, obs = exp.env_fns.reset(reset_key)

        def body(carry, step_key):
            env_state, obs, prev_world = carry
            action = render.lane_action(nets, params, obs, k, step_key, sample)
            fk_prev = env_state.feet_prev  # [n, j, 3] F_H feet at t - dt
            env_state, obs, _, info = exp.env_fns.step(env_state, action)
            fk = env_state.feet_prev  # [n, j, 3] F_H feet of this step (the estimate's input)
            a_est = jnp.argmin(fk[..., 2].min(axis=1))
            world = world_feet(env_state.data)  # [n, j, 3]
            j = jnp.argmin(world[a_est, :, 2])
            a_true = jnp.argmin(world[..., 2].min(axis=1))
            r = env_state.data.site_xmat[torso].reshape(3, 3)
            yaw = jnp.arctan2(r[1, 0], r[0, 0])
            c, s = jnp.cos(yaw), jnp.sin(yaw)
            heading = jnp.array([c * v_hat[0] - s * v_hat[1], s * v_hat[0] + c * v_hat[1]])
            foot_vel = (world[a_est, j, :2] - prev_world[a_est, j, :2]) / dt
            true_v = v_hat[0] * info["privileged/vx"] + v_hat[1] * info["privileged/vy"]
            out = {
                "a_est": a_est,
                "a_true": a_true,
                "term": info[f"reward/torso_velocity_{way}"],
                "gate": info["reward/rotation_gate"],
                "true_v": true_v,
                "foot_v": jnp.dot(heading, foot_vel),
                "foot_z": world[a_est, j, 2],
                "feet_z": world[..., 2].min(axis=1),  # [n]
                "over_step_v": over_step_estimate(fk, fk_prev),
            }
            return (env_state, obs, world), out

        carry = (env_state, obs, world_feet(env_state.data))
        _, out = jax.lax.scan(body, carry, jax.random.split(noise_key, exp.env_fns.episode_steps))
        return out

    return jax.jit(run)


def _signed(x: float) -> str:
    """A bias over a subset of steps; "—" where the subset was empty (its mean is NaN)."""
    return "—" if np.isnan(x) else f"{x:+.3f}"


def main(argv=None) -> None:
    import jax
    from actuator_probe import resting_height  # a sibling script

    from hebijax import render

    args, exp, policy, _, lane = render.probe_lane(
        argv, "stance_probe", __doc__.splitlines()[0], task="walk_forward"
    )
    seq = exp.env_fns.sequence_steps
    print(
        "| policy | ep. | seq. | est. v | true v | bias | -foot a world v | a not lowest "
        "| a switches | a down | bias: down, steady | bias: switch steps | bias: a up "
        "| over-step est. v | over-step bias | over-step bias: switch steps |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    for mode in ("sampled", "mean"):
        fn = episode_fn(exp, args.task, lane, sample=mode == "sampled")
        for episode in range(args.episodes):
            o = {
                k: np.asarray(v)
                for k, v in jax.device_get(fn(policy, jax.random.key(episode))).items()
            }
            est = estimate_from_terms(o["term"], o["gate"])
            a = o["a_est"]
            own_rest = resting_height(o["feet_z"])[a]  # foot a's resting height in the episode
            h_mm = 1000.0 * (o["foot_z"] - own_rest)
            for s in range(0, len(est) - seq + 1, seq):
                w = slice(s, s + seq)
                m = stance_summary(
                    a[w],
                    o["a_true"][w],
                    est[w],
                    o["true_v"][w],
                    o["foot_v"][w],
                    h_mm[w],
                    o["over_step_v"][w],
                )
                print(
                    f"| {mode} | {episode} | {s // seq + 1} | {m['est_v']:.3f} | {m['true_v']:.3f} "
                    f"| {m['bias']:+.3f} | {m['minus_foot_v']:+.3f} | {m['share_not_lowest']:.0%} "
                    f"| {m['share_switch']:.0%} | {m['share_down']:.0%} "
                    f"| {_signed(m['bias_down_steady'])} | {_signed(m['bias_switch'])} "
                    f"| {_signed(m['bias_up'])} | {m['over_step_v']:.3f} "
                    f"| {m['over_step_bias']:+.3f} | {_signed(m['over_step_bias_switch'])} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
