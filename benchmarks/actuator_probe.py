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
Per sequence and foot it also prints how the feet meet the floor: `down`, the share of steps the
foot is down (within 5 mm above its resting height, the 10th percentile of its height over the
episode: the lowest height itself is a soft-contact spike, up to ~12 mm below rest under an impact;
the duty factor of a stepping foot), `v down`, the mean speed of a down foot along the torso's
heading (m/s; ~0 for a planted foot, negative when it slides back under a push), and `drag`, the
share of its down steps on which it moves forward faster than 0.1 m/s (a swing that scuffs the floor
instead of lifting clear). Foot speeds are differences of the foot's position between control steps.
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
DOWN_M = 0.005  # a foot is down within 5 mm above its resting height
REST_PERCENTILE = 10  # a foot's resting height: this percentile of its height over the episode
DRAG_SPEED = 0.1  # m/s: a down foot moving forward faster than this is dragged, not planted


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


def foot_summary(
    height: np.ndarray, forward_v: np.ndarray, rest: np.ndarray, down_m: float = DOWN_M
) -> dict:
    """Feet over one sequence: height [T, n] (m, each foot's lowest point), forward_v [T, n]
    (m/s, along the torso's heading), rest [n] (each foot's resting height, `resting_height`).
    Per foot [n]: `down` share of steps, mean forward speed when down (`v_down`, NaN if never
    down) and the share of down steps moving forward faster than DRAG_SPEED (`drag`)."""
    down = np.asarray(height) <= np.asarray(rest) + down_m  # [T, n]
    v = np.asarray(forward_v, np.float64)
    n_down = down.sum(axis=0)  # [n]
    with np.errstate(invalid="ignore", divide="ignore"):
        v_down = np.where(down, v, 0.0).sum(axis=0) / n_down
        drag = (down & (v > DRAG_SPEED)).sum(axis=0) / n_down
    return {"down": down.mean(axis=0), "v_down": v_down, "drag": np.where(n_down > 0, drag, 0.0)}


def resting_height(height: np.ndarray) -> np.ndarray:
    """[T, n] heights over an episode -> [n] each foot's resting height (REST_PERCENTILE)."""
    return np.percentile(np.asarray(height, np.float64), REST_PERCENTILE, axis=0)


def feet_series(data, foot_sites, torso_site):
    """(height [n], horizontal position [n, 2], heading [2]) of one step's mjx data: each foot's
    lowest point and the mean of its points; the torso's x axis in the floor plane."""
    import jax.numpy as jnp

    pos = data.site_xpos[foot_sites]  # [n, j, 3]
    r = data.site_xmat[torso_site]
    heading = jnp.stack([r[0, 0], r[1, 0]]) / jnp.hypot(r[0, 0], r[1, 0])
    return pos[..., 2].min(axis=1), pos[..., :2].mean(axis=1), heading


def forward_speeds(xy: np.ndarray, heading: np.ndarray, dt: float) -> np.ndarray:
    """Foot positions [T, n, 2] and headings [T, 2] -> speed along the heading [T, n] (m/s): the
    backward difference of position (0 on the first step)."""
    xy = np.asarray(xy, np.float64)
    v = np.zeros_like(xy)
    v[1:] = (xy[1:] - xy[:-1]) / dt
    return np.einsum("tnk,tk->tn", v, np.asarray(heading, np.float64))


def episode_fn(exp, task: str, lane: int, sample: bool, speed_scale: float = 1.0):
    """Jitted fn(policy params, key) -> (per-step series of one episode: the offset d, q, q̇, p̄,
    T_w [T, A], the true forward speed vx [T], the feet's lowest heights foot_z [T, n],
    positions foot_xy [T, n, 2] and the torso's heading [T, 2]; the episode's actuator numbers
    max_speed, kp, clamp [A], as randomised at its reset, max_speed times `speed_scale`)."""
    import jax
    from gait_probe import scale_max_speed  # a sibling script

    from hebijax import actuators, render
    from hebijax.experiment import action_to_offset
    from hebijax.sacx import agent

    k = exp.lane_tasks(lane).index(task)
    nets = agent.build(exp.agent_config, exp.env_fns).nets
    spec = exp.creature.spec
    adr, dof = np.asarray(spec.joint_qpos_adr), np.asarray(spec.joint_dof_adr)
    foot_sites = np.asarray(spec.foot_site_ids)  # [n, j]
    torso_site = spec.torso_site_id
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
            out["foot_z"], out["foot_xy"], out["heading"] = feet_series(
                data, foot_sites, torso_site
            )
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
    seq, dt = exp.env_fns.sequence_steps, exp.env_config.control_dt
    runs = []  # (mode, episode, per-step series, per-joint constants)
    for mode in ("sampled", "mean"):
        fn = episode_fn(exp, args.task, lane, mode == "sampled", args.speed_scale)
        for episode in range(args.episodes):
            o, numbers = jax.device_get(fn(policy, jax.random.key(episode)))
            o = {name: np.asarray(v) for name, v in o.items()}
            runs.append((mode, episode, o, bounds | {n: np.asarray(v) for n, v in numbers.items()}))
    print_roles(runs, spec, seq, dt)
    print_feet(runs, tuple(f"foot {i + 1}" for i in range(spec.n_feet)), seq, dt)


def print_roles(runs, spec, seq: int, dt: float) -> None:
    """The per-role table (module doc) of every probed episode, per sequence."""
    roles = list(dict.fromkeys(joint_role(n) for n in spec.joint_names))
    print(
        "| policy | ep. | seq. | true vx | role (model, max speed) | at d bound | amp (rad) "
        "| freq (Hz) | q̇ p90 / max | at speed | at clamp | track (rad) | T_w max (°C) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    for mode, episode, o, consts in runs:
        for s in range(0, len(o["vx"]) - seq + 1, seq):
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


def print_feet(runs, feet: tuple[str, ...], seq: int, dt: float) -> None:
    """The feet table (module doc) of every probed episode, per sequence, one column per foot."""
    print(
        f"\nFeet ({', '.join(feet)}): down share / mean forward speed when down (m/s) / drag\n"
        "| policy | ep. | seq. | true vx | " + " | ".join(feet) + " |\n"
        "|---|---|---|---|" + "---|" * len(feet)
    )
    for mode, episode, o, _ in runs:
        v = forward_speeds(o["foot_xy"], o["heading"], dt)  # [T, n]
        rest = resting_height(o["foot_z"])  # [n] over the episode
        for s in range(0, len(v) - seq + 1, seq):
            w = slice(s, s + seq)
            f = foot_summary(o["foot_z"][w], v[w], rest)
            cells = " | ".join(
                f"{d:.2f} / {u:+.3f} / {g:.2f}"
                for d, u, g in zip(f["down"], f["v_down"], f["drag"], strict=True)
            )
            print(f"| {mode} | {episode} | {s // seq + 1} | {o['vx'][w].mean():.3f} | {cells} |")


if __name__ == "__main__":
    main()
