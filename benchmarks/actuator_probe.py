"""Probe: what bounds a trained gait, the actuators or the action range?

Runs one lane's policy from a `hebijax.train` checkpoint (as `policy_probe.py`: sampled as the
actor acts, and its mean) and records per control step, for every actuated joint: the set-point
offset d the policy asks for (its action in [-1, 1] mapped onto [δmin, δmax],
`experiment.action_to_offset`), the joint angle q and speed q̇, the filtered set point p̄ the
module tracks, and the winding temperature. Per 400-step sequence and
per joint role (the creature's joint names without their leg prefix: base, shoulder, elbow, ...)
it prints:
- `at d bound`: share of joint-steps whose offset is at δmin or δmax (the action at ±1),
- `amp`: the joint's standard deviation over the sequence (rad), `freq`: the peak of the role's
  summed power spectrum of q̇ (Hz; the gait's step frequency when the role swings periodically;
  q̇ rather than q, so that a slow drift of the pose does not hide it),
- `q̇ p90 / max`: the 90th percentile of |q̇| over the role's max speed (HEBI URDF velocity), and
  `at speed`: the share of joint-steps at 0.9 of it or above (the motor model fades torque there),
- `at clamp`: the share whose position loop asks for its clamp, |kp·(p̄ − q)| >= clamp,
- `track`: the mean |p̄ − q| (rad), and `T_w max` (°C).
A role whose joints sit at their action bound most of the time is bounded by the action range
(its δ values are estimates, `creatures/zoo.py`); one at its speed or clamp, by the actuator.
Sampling is per control step (25 ms), so speeds between steps are not seen and frequencies above
20 Hz alias.

`--speed-scale S` (a what-if, as in `gait_probe.py`) multiplies every module's max speed at
reset: the same policy on a faster-limited actuator.

Usage:
    python benchmarks/actuator_probe.py /tmp/runs/cpu_d4_walk_s2 --task walk_forward --episodes 2
    python benchmarks/actuator_probe.py /tmp/runs/cpu_d4_walk_s2 --speed-scale 2
"""

from __future__ import annotations

import numpy as np

AT_SPEED = 0.9  # share of the max speed from which a joint-step counts as at speed


def joint_role(name: str) -> str:
    """'lf_shoulder' -> 'shoulder'; a name without a leg prefix is its own role."""
    return name.split("_", 1)[1] if "_" in name else name


def peak_frequency(q: np.ndarray, dt: float) -> float:
    """q [T, J] -> the frequency (Hz) of the largest peak of the joints' summed power spectrum,
    each joint's mean removed; 0 for a constant signal."""
    q = np.asarray(q, np.float64)
    power = (np.abs(np.fft.rfft(q - q.mean(axis=0), axis=0)) ** 2).sum(axis=1)  # [T//2 + 1]
    freqs = np.fft.rfftfreq(q.shape[0], dt)
    if power[1:].max(initial=0.0) <= 0.0:
        return 0.0
    return float(freqs[1 + np.argmax(power[1:])])


def role_summary(
    action: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    p_cmd: np.ndarray,
    t_winding: np.ndarray,
    d_low: np.ndarray,
    d_high: np.ndarray,
    max_speed: np.ndarray,
    kp: np.ndarray,
    clamp: np.ndarray,
    dt: float,
) -> dict:
    """One role's joints over one sequence: series [T, J] (`action`: the offset d, rad),
    constants [J]; see the module doc."""
    action, q, qd, p_cmd = (np.asarray(x, np.float64) for x in (action, q, qd, p_cmd))
    edge = 1e-4 * (d_high - d_low)  # [J] float slack of the [-1, 1] -> [δmin, δmax] map
    at_bound = (action <= d_low + edge) | (action >= d_high - edge)
    speed = np.abs(qd) / max_speed
    loop = np.abs(kp * (p_cmd - q))
    return {
        "at_bound": float(at_bound.mean()),
        "amp": float(q.std(axis=0).mean()),
        "freq": peak_frequency(qd, dt),
        "speed_p90": float(np.percentile(speed, 90)),
        "at_speed": float((speed >= AT_SPEED).mean()),
        "at_clamp": float((loop >= clamp * (1.0 - 1e-4)).mean()),
        "track": float(np.abs(p_cmd - q).mean()),
        "t_winding_max": float(np.max(t_winding)),
    }


def episode_fn(exp, task: str, lane: int, sample: bool, speed_scale: float = 1.0):
    """Jitted fn(policy params, key) -> (per-step series of one episode: the offset d, q, q̇, p̄,
    T_w [T, A] and the true forward speed vx [T]; the episode's actuator numbers max_speed,
    kp, clamp [A], as randomised at its reset, max_speed times `speed_scale`)."""
    import jax
    from gait_probe import scale_max_speed  # a sibling script

    from hebijax import actuators, render
    from hebijax.experiment import action_to_offset
    from hebijax.sacx import agent

    k = exp.lane_tasks(lane).index(task)
    nets = agent.build(exp.agent_config, exp.env_fns).nets
    spec = exp.creature.spec
    adr, dof = np.asarray(spec.joint_qpos_adr), np.asarray(spec.joint_dof_adr)
    low, high = np.asarray(spec.action_low), np.asarray(spec.action_high)  # [A]

    def run(params, key):
        reset_key, noise_key = jax.random.split(key)
        env_state, obs = exp.env_fns.reset(reset_key)
        scaled = scale_max_speed(env_state.actuator_params, speed_scale)
        env_state = env_state.replace(actuator_params=scaled)

        def body(carry, step_key):
            env_state, obs = carry
            action = render.lane_action(nets, params, obs, k, step_key, sample)  # [A]
            env_state, obs, _, info = exp.env_fns.step(env_state, action)
            data = env_state.data
            out = {
                "action": action_to_offset(action, low, high),
                "q": data.qpos[adr],
                "qd": data.qvel[dof],
                "p_cmd": actuators.filter_output(env_state.actuator),
                "t_winding": env_state.actuator.t_winding,
                "vx": info["privileged/vx"],
            }
            return (env_state, obs), out

        a = env_state.actuator_params
        numbers = {"max_speed": a.max_speed, "kp": a.pos_kp, "clamp": a.pos_clamp}
        keys = jax.random.split(noise_key, exp.env_fns.episode_steps)
        return jax.lax.scan(body, (env_state, obs), keys)[1], numbers

    return jax.jit(run)


def _add_speed_scale(parser) -> None:
    parser.add_argument(
        "--speed-scale",
        type=float,
        default=1.0,
        help="what-if: every module's max speed times this (default 1: HEBI's ratings)",
    )


def main(argv=None) -> None:
    import jax

    from hebijax import render

    args, exp, policy, _, lane = render.probe_lane(
        argv,
        "actuator_probe",
        __doc__.splitlines()[0],
        task="walk_forward",
        add_arguments=_add_speed_scale,
    )
    if not args.speed_scale > 0:
        raise SystemExit(f"actuator_probe: --speed-scale={args.speed_scale}: must be > 0")
    if args.speed_scale != 1.0:
        print(f"what-if: every module's max speed x{args.speed_scale:g}")
    spec = exp.creature.spec
    bounds = {"d_low": np.asarray(spec.action_low), "d_high": np.asarray(spec.action_high)}
    roles = list(dict.fromkeys(joint_role(n) for n in spec.joint_names))
    seq, dt = exp.env_fns.sequence_steps, exp.env_config.control_dt
    print(
        "| policy | ep. | seq. | true vx | role (model, max speed) | at d bound | amp (rad) "
        "| freq (Hz) | q̇ p90 / max | at speed | at clamp | track (rad) | T_w max (°C) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    for mode in ("sampled", "mean"):
        fn = episode_fn(exp, args.task, lane, mode == "sampled", args.speed_scale)
        for episode in range(args.episodes):
            o, numbers = jax.device_get(fn(policy, jax.random.key(episode)))
            o = {name: np.asarray(v) for name, v in o.items()}
            consts = bounds | {name: np.asarray(v) for name, v in numbers.items()}
            for s in range(0, exp.env_fns.episode_steps - seq + 1, seq):
                w = slice(s, s + seq)
                for role in roles:
                    j = [i for i, n in enumerate(spec.joint_names) if joint_role(n) == role]
                    series = [o[x][w][:, j] for x in ("action", "q", "qd", "p_cmd", "t_winding")]
                    c = [consts[x][j] for x in ("d_low", "d_high", "max_speed", "kp", "clamp")]
                    m = role_summary(*series, *c, dt)
                    model = spec.hebi_models[j[0]]
                    print(
                        f"| {mode} | {episode} | {s // seq + 1} | {o['vx'][w].mean():.3f} "
                        f"| {role} ({model}, {c[2][0]:.2f} rad/s) | {m['at_bound']:.2f} "
                        f"| {m['amp']:.3f} | {m['freq']:.2f} | {m['speed_p90']:.2f} "
                        f"| {m['at_speed']:.3f} | {m['at_clamp']:.3f} | {m['track']:.3f} "
                        f"| {m['t_winding_max']:.1f} |"
                    )


if __name__ == "__main__":
    main()
