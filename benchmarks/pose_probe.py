"""Probe: where a creature settles under a constant action, and what touches the floor.

The robot is reset and held at one constant action for a few seconds: zero (set-points at the
default pose) or offsets per joint kind or joint: `knee=-0.3` moves every joint whose name ends
in `_knee` 0.3 rad towards zero, `lb_knee=-0.3` moves one joint (clipped to the action range).
Offsets and errors are signed like the joint's default angle, so mirrored legs move alike: +
bends a bent joint further. It prints the torso height and tilt, the mean set-point error per
joint kind (the sag the position loop allows under load), the largest joint torque and winding
temperature, and which bodies touch the floor away from every foot point at the end (MuJoCo C
contacts at the final pose). It asks whether a pose, e.g. a standing Dog, is reachable within
the action range at all, and what the zero action's stance rests on.

Usage:
    python benchmarks/pose_probe.py dog
    python benchmarks/pose_probe.py dog --action knee=0.6 --action hip=-0.3
"""

from __future__ import annotations

import argparse

import numpy as np

from hebijax.creatures import joint_kind, parse_action_ranges, parse_kind_value


def _parse_kind_values(items: list[str], flag: str, counts: tuple[int, ...], expected: str):
    """["KIND=V[:V]", ...] -> {KIND: (V, ...)} with len in `counts`; ValueError names item, flag."""
    out = {}
    for item in items:
        parsed = parse_kind_value(item)
        if parsed is None or len(parsed[1]) not in counts:
            raise ValueError(f"{flag} {item!r}: expected {expected}")
        out[parsed[0]] = parsed[1]
    return out


def parse_offsets(items: list[str], flag: str = "--action") -> dict[str, float]:
    """["knee=0.6", ...] -> {"knee": 0.6}; raises ValueError naming the bad item and `flag`."""
    parsed = _parse_kind_values(items, flag, (1,), "KIND=RAD, e.g. knee=0.6")
    return {k: v[0] for k, v in parsed.items()}


def parse_ranges(items: list[str], flag: str = "--range") -> dict[str, float | tuple[float, float]]:
    """["knee=0.6", "hip=0.2:0.5"] -> {"knee": 0.6, "hip": (0.2, 0.5)}: one range either way, or
    STRAIGHTEN:FOLD rad (`creatures.with_action_range`); ValueError names the bad item and flag."""
    return parse_action_ranges(",".join(items), flag)


def add_range_argument(parser) -> None:
    """The probes' repeatable `--range KIND=RAD | KIND=STRAIGHTEN:FOLD` what-if flag (read it
    with `parse_ranges(args.range)`)."""
    parser.add_argument(
        "--range",
        action="append",
        default=[],
        help="KIND=RAD (±RAD) or KIND=STRAIGHTEN:FOLD: what-if action range of that joint kind "
        "(repeatable; creatures.with_action_range)",
    )


def range_label(ranges: dict) -> str:
    """{"knee": 0.6, "hip": (0.2, 0.5)} -> " knee ±0.6 hip 0.2:0.5" (straighten:fold)."""
    return "".join(
        f" {k} {v[0]:g}:{v[1]:g}" if isinstance(v, tuple) else f" {k} ±{v:g}"
        for k, v in ranges.items()
    )


def mirror_sign(default_pose) -> np.ndarray:
    """[A] sign of each joint's default angle (+1 where it is 0): the mirrored legs' convention."""
    return np.where(np.asarray(default_pose) < 0, -1.0, 1.0)


def action_for(joint_names, default_pose, low, high, offsets: dict[str, float]) -> np.ndarray:
    """Constant action [A]: offsets per joint kind or joint, mirror-signed, clipped to [low, high].

    A joint's own key ('lb_knee') wins over its kind's ('knee'); unknown keys raise ValueError
    naming them and the allowed keys.
    """
    kinds = [joint_kind(n) for n in joint_names]
    unknown = sorted(set(offsets) - set(kinds) - set(joint_names))
    if unknown:
        allowed = sorted(set(kinds)) + list(joint_names)
        raise ValueError(f"--action keys {unknown} are neither joint kinds nor joints of {allowed}")
    raw = [offsets.get(n, offsets.get(k, 0.0)) for n, k in zip(joint_names, kinds, strict=True)]
    raw = np.array(raw) * mirror_sign(default_pose)
    return np.clip(raw, np.asarray(low), np.asarray(high)).astype(np.float32)


def floor_contacts(mj_model, qpos: np.ndarray, foot_sites, near: float = 0.05) -> list[str]:
    """Bodies touching the floor (geom 0's body) at this pose away from every foot point.

    A contact counts as a foot's when it lies within `near` m of a foot reference point; any
    other robot contact (a shin, a knee, the torso) is listed as "<body> (<z> m)".
    """
    import mujoco

    d = mujoco.MjData(mj_model)
    d.qpos[:] = qpos
    mujoco.mj_forward(mj_model, d)
    feet = d.site_xpos[np.asarray(foot_sites).reshape(-1)]  # [n*j, 3]
    found = {}
    for c in d.contact[: d.ncon]:
        bodies = (int(mj_model.geom_bodyid[c.geom1]), int(mj_model.geom_bodyid[c.geom2]))
        if 0 not in bodies or bodies == (0, 0):
            continue
        if np.linalg.norm(feet - c.pos, axis=1).min() < near:
            continue
        body = bodies[0] or bodies[1]
        found[mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_BODY, body)] = float(c.pos[2])
    return [f"{name} ({z:.2f} m)" for name, z in sorted(found.items())]


def settle(name: str, offsets: dict[str, float], seconds: float) -> dict:
    """Hold the constant action for `seconds`; the final stance as plain numbers and names."""
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv
    from hebijax.render import torso_tilt

    c = creatures.load(name)
    s = c.spec
    cfg = henv.EnvConfig()
    offsets_rad = action_for(s.joint_names, s.default_pose, s.action_low, s.action_high, offsets)
    action = jnp.asarray(offsets_rad)  # [A]
    dofs = jnp.asarray(s.joint_dof_adr)

    def body(state, _):
        state = henv.step(c, cfg, state, action)[0]
        return state, jnp.abs(state.data.qfrc_actuator[dofs]).max()  # N·m

    steps = round(seconds / cfg.control_dt)

    def run(key):  # reset and hold in one program: eager reset dispatches ~500 tiny compiles
        return jax.lax.scan(body, henv.reset(c, cfg, key)[0], None, length=steps)

    state, torques = jax.jit(run)(jax.random.key(0))
    qpos = np.asarray(state.data.qpos)
    joints = qpos[np.asarray(s.joint_qpos_adr)]  # [A]
    error = np.asarray(s.default_pose) + offsets_rad - joints  # [A] set-point - position
    error = error * mirror_sign(s.default_pose)  # + : the joint sits less bent than commanded
    sag: dict[str, list[float]] = {}
    for kind, e in zip((joint_kind(n) for n in s.joint_names), error, strict=True):
        sag.setdefault(kind, []).append(float(e))
    root = s.root_qpos_adr
    return {
        "torso_z": float(state.data.xpos[s.torso_body_id, 2]),
        "tilt": float(torso_tilt(qpos[None, root : root + 7])[0]),
        "sag": {k: float(np.mean(v)) for k, v in sag.items()},
        "max_torque": float(np.asarray(torques).max()),
        "max_winding_temp": float(np.asarray(state.actuator.t_winding).max()),
        "touching": floor_contacts(c.mj_model, qpos, s.foot_site_ids),
    }


def row(name: str, offsets: dict[str, float], r: dict) -> str:
    what = ", ".join(f"{k}={v:+.2f}" for k, v in offsets.items()) or "zero"
    sag = ", ".join(f"{k} {v:+.2f}" for k, v in r["sag"].items())
    return (
        f"| {name} | {what} | {r['torso_z']:.3f} | {r['tilt']:.3f} | {sag} | "
        f"{r['max_torque']:.1f} | {r['max_winding_temp']:.1f} | "
        f"{', '.join(r['touching']) or 'feet only'} |"
    )


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creatures", nargs="+")
    p.add_argument("--action", action="append", default=[], help="KIND=RAD offset, repeatable")
    p.add_argument("--seconds", type=float, default=3.0, help="time held at the action")
    args = p.parse_args(argv)
    offsets = parse_offsets(args.action)
    print(
        "| creature | action | torso z (m) | tilt (rad) | set-point error per joint kind (rad) | "
        "max torque (N·m) | max winding temp (°C) | non-foot floor contacts |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name in args.creatures:
        print(row(name, offsets, settle(name, offsets, args.seconds)), flush=True)


if __name__ == "__main__":
    main()
