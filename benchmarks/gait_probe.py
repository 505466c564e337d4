"""Probe: how fast can a creature walk under an open-loop periodic gait, and does the walk reward
see it?

Each joint follows a(t) = clip(c + A·sin(2π f t + φ), -1, 1) in the policy's action units
(mapped to [δmin, δmax] as the experiment maps them), from reset, for `--seconds`. A
cross-entropy search (`--population` gaits per round, vmapped, `--rounds` rounds) over the
offsets c, amplitudes A and phases φ of every joint and one frequency f maximises the true
forward speed (privileged vx in F_H, the quantity WalkForward's criterion scores) over the
last half of the run, less 1 m/s per radian by which the largest |roll|, |pitch| exceeds 0.4
rad (the success bound). `--objective reward` maximises the WalkForward reward instead (its
mean per step over the last half, less the same tilt penalty): what the learner is paid, rotation
gate included. It prints, for the best gait met:
- the true mean vx, and the reward's own estimate of it (the stand foot's FK velocity,
  `rewards.torso_velocity_xy`): their means and their per-step correlation;
- the mean WalkForward reward per step (`rewards.walk_reward`), times 400 for a sequence;
- the share of saturated joint-steps, the hottest winding and the largest tilt.
`--shared` searches far fewer numbers: one mirrored waveform per joint kind shared by every
leg, and a phase per leg (13 numbers for Daisy4, against 37). A gait found is a lower bound on
what the creature can walk with this actuator model and action range; the paper's Daisy4
walked at 0.62 m/s, and the criterion needs 0.1 m/s.

Usage:
    python benchmarks/gait_probe.py daisy4 --rounds 10 --population 64
    python benchmarks/gait_probe.py daisy4 --range base=0.8   # a what-if action range
    python benchmarks/gait_probe.py daisy4 --shared   # one waveform per joint kind, 13 numbers
    python benchmarks/gait_probe.py daisy4 --objective reward   # the best-paid gait
    python benchmarks/gait_probe.py daisy4 --params=-0.23,0.05,...  # "=": it may start with -
    python benchmarks/gait_probe.py daisy4 --params=... --frequencies 1.2,1.8,2.4 \
        --speed-scale 2   # that gait at other frequencies, every module's max speed x2

`--speed-scale S` is a what-if of the actuator model, as `--range` is of the action range: it
multiplies every module's max speed (HEBI's URDF velocity, from which the motor model fades the
torque; `actuators.motor`), leaving the back-EMF torque-speed line as it is. HEBI rates those
speeds at 24 V, while the firmware allows the equivalent of 36 V (HEBI.md §1.1, §1.3).
"""

from __future__ import annotations

import argparse

import numpy as np

TILT_BOUND = 0.4  # rad, the success criterion's |roll|, |pitch| bound (hebijax.tasks)
FREQ_RANGE = (0.25, 3.0)  # Hz, the searched gait frequencies


def gait_actions(params: np.ndarray, times: np.ndarray, n_joints: int):
    """params [3A + 1] = (c [A], A [A], φ [A], f) -> actions [T, A] in [-1, 1] at times [T] (s).

    f is clipped to FREQ_RANGE; numpy or jax arrays (traceable)."""
    if isinstance(params, np.ndarray):
        xp = np
    else:
        import jax.numpy as xp
    c, amp = params[:n_joints], params[n_joints : 2 * n_joints]
    phase, f = params[2 * n_joints : 3 * n_joints], xp.clip(params[3 * n_joints], *FREQ_RANGE)
    wave = xp.sin(2.0 * np.pi * f * times[:, None] + phase[None, :])  # [T, A]
    return xp.clip(c[None, :] + amp[None, :] * wave, -1.0, 1.0)


def gait_score(vx: np.ndarray, tilt: np.ndarray) -> np.ndarray:
    """vx [P, T] m/s, tilt [P, T] rad -> [P]: mean vx over the last half, less 1 m/s per rad of
    the whole run's largest tilt beyond TILT_BOUND."""
    half = vx.shape[1] // 2
    return vx[:, half:].mean(axis=1) - np.maximum(0.0, tilt.max(axis=1) - TILT_BOUND)


OBJECTIVES = ("speed", "reward")  # the scored series: true vx, or the walk reward per step


def check_objective(objective: str) -> None:
    """ValueError naming the allowed values unless `objective` is one of OBJECTIVES."""
    if objective not in OBJECTIVES:
        raise ValueError(f"--objective={objective!r}: allowed values are {', '.join(OBJECTIVES)}")


def objective_score(objective: str, vx, reward, tilt) -> np.ndarray:
    """[P] scores of the searched `objective` (OBJECTIVES) from vx, reward, tilt [P, T]."""
    check_objective(objective)
    return gait_score(vx if objective == "speed" else reward, tilt)


def summarise_gait(vx, est_vx, reward, tilt, sat, temp, terms=None) -> dict:
    """One gait's [T] series (terms [T, 3]) -> the printed summary (means over the last half)."""
    half = vx.shape[0] // 2
    v, e = vx[half:], est_vx[half:]
    corr = float(np.corrcoef(v, e)[0, 1]) if v.std() > 0 and e.std() > 0 else float("nan")
    terms = np.zeros((vx.shape[0], 3)) if terms is None else terms
    return {
        "terms": terms[half:].mean(axis=0),  # [3] r_torso, 0.5 r_feet, 0.1 r_up
        "vx": float(v.mean()),
        "est_vx": float(e.mean()),
        "corr": corr,
        "reward": float(reward[half:].mean()),
        "saturation": float(sat.mean()),
        "max_winding": float(temp.max()),
        "max_tilt": float(tilt.max()),
    }


def scale_max_speed(params, speed_scale: float):
    """ActuatorParams with every module's max speed times `speed_scale` (> 0; ValueError)."""
    if not speed_scale > 0:
        raise ValueError(f"--speed-scale={speed_scale!r}: must be a number > 0")
    return params.replace(max_speed=params.max_speed * speed_scale)


def with_frequency(params: np.ndarray, f: float) -> np.ndarray:
    """The gait params [3A + 1] with its frequency (the last number) set to `f` Hz."""
    return np.concatenate([np.asarray(params, np.float64)[:-1], [f]])


def make_walker(
    name: str,
    seconds: float,
    ranges: dict | None = None,
    stand_foot: str = "lowest_at_t",
    speed_scale: float = 1.0,
):
    """(joint names, jitted fn: params [P, 3A + 1] -> vx, est_vx, walk reward, tilt,
    saturation, hottest winding, each [P, T], and the reward's terms [P, T, 3]); the reward
    reads its velocity estimate with `stand_foot` (env.EnvConfig.stand_foot); every module's
    max speed is scaled by `speed_scale` (`scale_max_speed`)."""
    import jax
    import jax.numpy as jnp

    from hebijax import creatures, rewards
    from hebijax import env as henv
    from hebijax.experiment import action_to_offset

    c = creatures.with_action_range(creatures.load(name), ranges or {})
    s, cfg = c.spec, henv.EnvConfig(stand_foot=stand_foot)
    low, high = jnp.asarray(s.action_low), jnp.asarray(s.action_high)
    steps = round(seconds / cfg.control_dt)
    times = jnp.arange(steps) * cfg.control_dt  # [T]
    state0 = jax.jit(lambda k: henv.reset(c, cfg, k)[0])(jax.random.key(0))  # one program
    state0 = state0.replace(actuator_params=scale_max_speed(state0.actuator_params, speed_scale))
    forward = (1.0, 0.0)

    def one(params):
        actions = gait_actions(params, times, s.act_dim)  # [T, A]

        def body(state, a):
            state, _, proprio, info = henv.step(c, cfg, state, action_to_offset(a, low, high))
            p = info["privileged"]
            est = rewards.torso_velocity_xy(proprio)[0]
            r = rewards.walk_reward(proprio, forward)
            tilt = jnp.maximum(jnp.abs(p["roll"]), jnp.abs(p["pitch"]))
            terms = jnp.stack(  # [3]: r_torso, 0.5 r_feet, 0.1 r_up (walk_reward's sum)
                [
                    rewards.torso_velocity(proprio, forward),
                    0.5 * rewards.feet_swing(proprio, forward),
                    0.1 * rewards.upright(proprio),
                ]
            )
            out = (p["vx"], est, r, tilt, info["saturation"], info["max_winding_temp"], terms)
            return state, out

        return jax.lax.scan(body, state0, actions)[1]

    return s.joint_names, jax.jit(jax.vmap(one))


def initial_distribution(n_joints: int, std: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std of the first round: offsets 0, amplitudes `std`, phases spread over ±π,
    frequency 1 Hz ± 0.5."""
    mean = np.concatenate([np.zeros(n_joints), np.full(n_joints, std), np.zeros(n_joints), [1.0]])
    spread = np.concatenate(
        [np.full(n_joints, std), np.full(n_joints, std), np.full(n_joints, np.pi), [0.5]]
    )
    return mean, spread


def shared_layout(joint_names, default_pose) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, int]:
    """(kind index [A], leg index [A], mirror sign [A], K kinds, L legs) of '<leg>_<kind>' joints;
    the sign is that of the default angle (+1 at 0), the mirrored legs' convention."""
    kinds = [n.rsplit("_", 1)[-1] for n in joint_names]
    legs = [n.rsplit("_", 1)[0] for n in joint_names]
    kind_names, leg_names = list(dict.fromkeys(kinds)), list(dict.fromkeys(legs))
    k = np.array([kind_names.index(x) for x in kinds])
    leg = np.array([leg_names.index(x) for x in legs])
    sign = np.where(np.asarray(default_pose) < 0, -1.0, 1.0)
    return k, leg, sign, len(kind_names), len(leg_names)


def shared_to_full(z: np.ndarray, joint_names, default_pose) -> np.ndarray:
    """Shared gait z = (c [K], A [K], ψ [K - 1], leg phase [L], f) -> params [3A + 1].

    Every leg runs one waveform per joint kind, mirror-signed: joint j of kind k on leg l gets
    offset s_j c_k, amplitude A_k and phase θ_l + ψ_k (ψ_0 = 0) + π where s_j < 0 (so the
    joint's action is s_j (c_k + A_k sin(2π f t + θ_l + ψ_k)))."""
    k, leg, sign, n_k, n_l = shared_layout(joint_names, default_pose)
    c, amp = z[:n_k], z[n_k : 2 * n_k]
    psi = np.concatenate([[0.0], z[2 * n_k : 3 * n_k - 1]])
    theta, f = z[3 * n_k - 1 : 3 * n_k - 1 + n_l], z[3 * n_k - 1 + n_l]
    phase = theta[leg] + psi[k] + np.pi * (sign < 0)
    return np.concatenate([sign * c[k], amp[k], phase, [f]])


def shared_distribution(n_kinds: int, n_legs: int, std: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std of the shared gait's first round (as `initial_distribution`)."""
    mean = np.concatenate(
        [np.zeros(n_kinds), np.full(n_kinds, std), np.zeros(n_kinds - 1 + n_legs), [1.0]]
    )
    spread = np.concatenate(
        [np.full(2 * n_kinds, std), np.full(n_kinds - 1 + n_legs, np.pi), [0.5]]
    )
    return mean, spread


def search(
    name,
    seconds,
    population=64,
    rounds=8,
    n_elite=8,
    seed=0,
    std=0.4,
    ranges=None,
    shared: bool = False,
    objective: str = "speed",
    stand_foot: str = "lowest_at_t",
    speed_scale: float = 1.0,
) -> dict:
    """Cross-entropy search for the best gait by `objective` (fastest, or best-paid by the walk
    reward): over every joint's (c, A, φ) and f, or with `shared` over one mirrored waveform per
    joint kind and a phase per leg (`shared_to_full`)."""
    from lift_probe import cem_update  # a sibling script

    check_objective(objective)  # before compiling

    from hebijax import creatures

    names, run = make_walker(name, seconds, ranges, stand_foot, speed_scale)
    n = len(names)
    pose = creatures.load(name).spec.default_pose
    rng = np.random.default_rng(seed)
    if shared:
        _, _, _, n_k, n_l = shared_layout(names, pose)
        mean, spread = shared_distribution(n_k, n_l, std)
        to_full = lambda z: shared_to_full(z, names, pose)  # noqa: E731
    else:
        mean, spread = initial_distribution(n, std)
        to_full = lambda z: z  # noqa: E731
    best = {"score": -np.inf}
    for r in range(rounds):
        samples = mean + spread * rng.standard_normal((population, mean.size))
        if r:
            samples[0] = mean  # the current mean is re-evaluated each round
        full = np.stack([to_full(z) for z in samples]).astype(np.float32)  # [P, 3A + 1]
        out = [np.asarray(x) for x in run(full)]  # 6 x [P, T], [P, T, 3]
        scores = objective_score(objective, out[0], out[2], out[3])
        i = int(np.argmax(scores))
        if scores[i] > best["score"]:
            best = {"score": float(scores[i]), "params": full[i].astype(np.float64)}
            best.update(summarise_gait(*(x[i] for x in out)))
        mean, spread = cem_update(samples, scores, n_elite)
        f = float(np.clip(best["params"][-1], *FREQ_RANGE))
        print(
            f"round {r + 1}/{rounds}: best: vx {best['vx']:.3f} m/s (reward's estimate "
            f"{best['est_vx']:.3f}), walk reward {400 * best['reward']:.0f} per 400 steps, "
            f"{f:.2f} Hz, tilt {best['max_tilt']:.2f} rad, "
            f"round median score {np.median(scores):.3f}",
            flush=True,
        )
    return best


def evaluate(
    name, seconds, params: np.ndarray, ranges=None, stand_foot="lowest_at_t", speed_scale=1.0
) -> list:
    """The summaries of gaits params [G, 3A + 1], one compiled call."""
    _, run = make_walker(name, seconds, ranges, stand_foot, speed_scale)
    out = [np.asarray(x) for x in run(np.asarray(params, np.float32))]
    return [{"params": g, **summarise_gait(*(x[i] for x in out))} for i, g in enumerate(params)]


def parse_params(text: str, n_joints: int) -> np.ndarray:
    """ "0.1,0.2,..." -> [3A + 1]; ValueError names the expected count."""
    values = np.array([float(v) for v in text.replace(" ", "").split(",") if v])
    if values.size != 3 * n_joints + 1:
        raise ValueError(
            f"--params has {values.size} numbers; this creature needs 3 x {n_joints} + 1 = "
            f"{3 * n_joints + 1} (offsets, amplitudes, phases per joint, then the frequency)"
        )
    return values


def table_row(label: str, r: dict) -> str:
    f = float(np.clip(r["params"][-1], *FREQ_RANGE))
    t = ", ".join(f"{x:.3f}" for x in r["terms"])
    return (
        f"| {label} | {f:.2f} | {r['vx']:.3f} | {r['est_vx']:.3f} | {r['corr']:.2f} | "
        f"{r['reward']:.3f} ({400 * r['reward']:.0f}) | {t} | {r['saturation']:.2f} | "
        f"{r['max_winding']:.0f} | {r['max_tilt']:.2f} |"
    )


def main(argv=None) -> None:
    from hebijax.rewards import STAND_FOOT_READINGS

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creature")
    p.add_argument("--seconds", type=float, default=6.0)
    p.add_argument("--population", type=int, default=64)
    p.add_argument("--rounds", type=int, default=8)
    p.add_argument("--elite", type=int, default=8)
    p.add_argument("--std", type=float, default=0.4, help="initial offset/amplitude std")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--shared",
        action="store_true",
        help="search one mirrored waveform per joint kind and a phase per leg (far fewer numbers)",
    )
    p.add_argument(
        "--objective",
        default="speed",
        choices=OBJECTIVES,
        help="speed: the true forward speed; reward: the WalkForward reward per step",
    )
    p.add_argument(
        "--params", default="", help="evaluate this gait (3A + 1 numbers) instead of searching"
    )
    p.add_argument(
        "--stand-foot",
        default="lowest_at_t",
        choices=STAND_FOOT_READINGS,
        help="the reward's velocity-estimate reading (env.EnvConfig.stand_foot)",
    )
    p.add_argument(
        "--speed-scale",
        type=float,
        default=1.0,
        help="what-if: every module's max speed times this (default 1: HEBI's ratings)",
    )
    p.add_argument(
        "--frequencies",
        default="",
        help="with --params: evaluate that gait at each of these frequencies (Hz, comma-separated)",
    )
    from pose_probe import add_range_argument, parse_ranges, range_label  # a sibling script

    add_range_argument(p)
    args = p.parse_args(argv)

    from hebijax import creatures

    ranges = parse_ranges(args.range, "--range")
    if not args.speed_scale > 0:
        p.error(f"--speed-scale={args.speed_scale}: must be a number > 0")
    if args.frequencies and not args.params:
        p.error("--frequencies needs --params (the gait to evaluate at each frequency)")
    try:
        freqs = [float(f) for f in args.frequencies.split(",") if f.strip()]
    except ValueError:
        p.error(f"--frequencies={args.frequencies!r}: expected Hz values like 1.2,1.8")
    if any(not FREQ_RANGE[0] <= f <= FREQ_RANGE[1] for f in freqs):
        p.error(f"--frequencies={args.frequencies!r}: each must lie in {FREQ_RANGE} Hz")
    label = args.creature + range_label(ranges)
    if args.speed_scale != 1.0:
        label += f", max speed x{args.speed_scale:g}"

    n = creatures.load(args.creature).spec.act_dim
    zero = np.zeros(3 * n + 1)
    extra = []
    if args.params:
        given = parse_params(args.params, n)
        gaits = [given, zero] + [with_frequency(given, f) for f in freqs]
        best, zero_r, *extra = evaluate(
            args.creature, args.seconds, np.stack(gaits), ranges, args.stand_foot, args.speed_scale
        )
    else:
        best = search(
            args.creature,
            args.seconds,
            args.population,
            args.rounds,
            args.elite,
            args.seed,
            args.std,
            ranges,
            args.shared,
            args.objective,
            args.stand_foot,
            args.speed_scale,
        )
        (zero_r,) = evaluate(
            args.creature, args.seconds, zero[None], ranges, args.stand_foot, args.speed_scale
        )
    print(
        "| creature, gait | gait Hz | true vx m/s | reward's vx estimate m/s | per-step corr "
        "| walk reward per step (x400) | terms: r_torso, 0.5 r_feet, 0.1 r_up "
        "| saturated share | hottest winding °C | max tilt rad |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    print(table_row(f"{label}, {'given' if args.params else 'best found'}", best))
    print(table_row(f"{label}, zero action", zero_r))
    for f, r in zip(freqs, extra, strict=True):
        print(table_row(f"{label}, given at {f:g} Hz", r))
    text = np.array2string(best["params"], precision=3, separator=",", max_line_width=10**4)
    print("gait params (c, A, φ per joint, then f):", text.strip("[]").replace(" ", ""))


if __name__ == "__main__":
    main()
