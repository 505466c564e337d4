"""Probe: how far a physics speed variant's joint motion departs from the shipped physics.

The fidelity check a speed variant (`--config.env.n_substeps=5`: 5 ms physics steps) needs before
it can be the default, on the joints where it is most at risk: the bipeds' ankles, whose spring
frequency is ~195 rad/s (ω·dt = 0.49 at 2.5 ms and 0.98 at 5 ms; benchmarks/NOTES.md). For each of
K lanes, from the same reset and with the same actions (random set-points held --hold seconds,
std 0.65 in [-1, 1] units, the untrained policy's spread), both physics run --seconds; the probe
reports per joint kind the RMS difference of the joint angles after --short seconds (less than the
time over which contact chaos separates two runs, so it measures the discretisation error), the
largest |joint speed| of each physics (ringing or blow-up shows here) and any NaN.

Usage:
    python benchmarks/substep_probe.py florence daisy4 --substeps 5
    python benchmarks/substep_probe.py florence --substeps 10 --opt ls_iterations=4
"""

from __future__ import annotations

import argparse

import numpy as np


def rollout_joints(c, cfg, keys, steps: int, hold_steps: int, std: float):
    """(qpos of the joints [K, T, A], qvel of the joints [K, T, A]) for K lanes of held noise."""
    import jax
    import jax.numpy as jnp

    from hebijax import env as henv
    from hebijax.experiment import action_to_offset

    s = c.spec
    low, high = jnp.asarray(s.action_low), jnp.asarray(s.action_high)
    qadr, dadr = np.asarray(s.joint_qpos_adr), np.asarray(s.joint_dof_adr)
    draw = jnp.arange(steps) // max(1, hold_steps)  # [T] index of the held draw

    def body(state, noise):
        d = action_to_offset(jnp.clip(std * noise, -1.0, 1.0), low, high)
        state = henv.step(c, cfg, state, d)[0]
        return state, (state.data.qpos[qadr], state.data.qvel[dadr])

    def lane(key):
        reset_key, noise_key = jax.random.split(key)
        state, _, _ = henv.reset(c, cfg, reset_key)
        noise = jax.random.normal(noise_key, (steps, s.act_dim))[draw]  # [T, A]
        return jax.lax.scan(body, state, noise)[1]

    q, v = jax.jit(jax.vmap(lane))(keys)
    return np.asarray(q), np.asarray(v)


def compare(
    name: str, substeps: int, lanes: int, seconds: float, short: float, hold: float, opt: str = ""
):
    """Markdown rows, one per joint kind, shipped physics against `substeps` physics steps and
    the MjModel.opt fields `opt` ("ls_iterations=4", as config.physics_opt)."""
    import jax

    from hebijax import configs, creatures
    from hebijax import env as henv
    from hebijax.creatures import joint_kind

    shipped_cfg = henv.EnvConfig()
    variant_cfg = henv.EnvConfig(n_substeps=substeps)
    base = creatures.load(name)
    fast = creatures.with_physics(
        base, timestep=variant_cfg.control_dt / substeps, opt=configs.parse_physics_opt(opt)
    )
    steps = round(seconds / shipped_cfg.control_dt)
    hold_steps = round(hold / shipped_cfg.control_dt)
    keys = jax.random.split(jax.random.key(0), lanes)
    q0, v0 = rollout_joints(base, shipped_cfg, keys, steps, hold_steps, 0.65)
    q1, v1 = rollout_joints(fast, variant_cfg, keys, steps, hold_steps, 0.65)
    t = round(short / shipped_cfg.control_dt) - 1  # index of the step ending at `short`
    dt = shipped_cfg.control_dt
    kinds = [joint_kind(n) for n in base.spec.joint_names]
    rows = []
    for r in kind_stats(q0, q1, v0, v1, kinds, t):
        bad = "-" if r["first_bad_step"] < 0 else f"{(r['first_bad_step'] + 1) * dt:.3g}"
        rows.append(
            f"| {name} | {r['kind']} | {r['rms']:.4f} | {r['peak_shipped']:.1f} | "
            f"{r['peak_variant']:.3g} | {r['nan_lanes']} | {bad} |"
        )
    return rows


BLOWN_UP_RAD_S = 1000.0  # a joint speed no HEBI module or fall comes near (X5-1: ~9 rad/s)


def first_bad_step(q, v) -> int:
    """The first step [of T] at which any lane's joint (q, v [K, T, A]) is NaN or faster than
    BLOWN_UP_RAD_S; -1 if none."""
    bad = (~np.isfinite(q) | ~(np.abs(v) <= BLOWN_UP_RAD_S)).any(axis=(0, 2))  # [T]
    return int(bad.argmax()) if bad.any() else -1


def kind_stats(q0, q1, v0, v1, kinds, t: int) -> list[dict]:
    """Per joint kind (in first-seen order): RMS over lanes and joints of q1 - q0 at step t, the
    peak |v| of each run over all steps, the number of lanes whose variant run has a NaN and the
    variant's `first_bad_step`.
    q*, v*: [K, T, A] (shipped 0, variant 1); kinds: [A] joint kind names."""
    out = []
    for kind in dict.fromkeys(kinds):
        cols = [i for i, k in enumerate(kinds) if k == kind]
        out.append(
            {
                "kind": kind,
                "rms": float(np.sqrt(np.nanmean((q1[:, t, cols] - q0[:, t, cols]) ** 2))),
                "peak_shipped": float(np.nanmax(np.abs(v0[..., cols]))),
                "peak_variant": float(np.nanmax(np.abs(v1[..., cols]))),
                "nan_lanes": int(np.isnan(q1[..., cols]).any(axis=(1, 2)).sum()),
                "first_bad_step": first_bad_step(q1[..., cols], v1[..., cols]),
            }
        )
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creatures", nargs="+")
    p.add_argument("--substeps", type=int, default=5, help="the variant's physics steps per step")
    p.add_argument("--lanes", type=int, default=8)
    p.add_argument("--seconds", type=float, default=5.0, help="length of each run (peak speeds)")
    p.add_argument("--short", type=float, default=0.25, help="when the angles are compared (s)")
    p.add_argument("--hold", type=float, default=0.25, help="seconds each random set-point holds")
    p.add_argument(
        "--opt", default="", help="the variant's MjModel.opt fields, e.g. ls_iterations=4"
    )
    args = p.parse_args(argv)
    print(
        f"| creature | joint kind | RMS angle difference at {args.short} s (rad) | "
        f"peak |speed|, shipped (rad/s) | peak |speed|, {args.substeps} substeps "
        f"{args.opt} | "
        "lanes with NaN (variant) | first NaN or > 1000 rad/s (s, variant) |"
    )
    print("|---|---|---|---|---|---|---|")
    for name in args.creatures:
        rows = compare(
            name, args.substeps, args.lanes, args.seconds, args.short, args.hold, args.opt
        )
        for row in rows:
            print(row, flush=True)


if __name__ == "__main__":
    main()
