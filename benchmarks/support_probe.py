"""Probe: can a creature lift one foot statically? Support margins after settling at zero action.

The robot is reset and held at zero action (set-points at the default pose) for 2 s; then, for
each foot i, the whole-robot centre of mass is tested against the support polygon of the other
feet (their lowest reference points, xy): inside or not, and the signed distance to the nearest
edge line (`lift_probe.polygon_margin`: negative outside).
A static LiftFoot_i without tilting the torso needs the COM inside (a quadruped's triangle); a
negative answer means the robot must shift its body or lean to lift that foot.

Usage:
    python benchmarks/support_probe.py daisy4 dog
"""

from __future__ import annotations

import argparse

import numpy as np


def probe(name: str, seconds: float = 2.0) -> list[str]:
    import jax
    import jax.numpy as jnp
    from lift_probe import polygon_margin  # sibling script (benchmarks/ is on sys.path)

    from hebijax import creatures
    from hebijax import env as henv

    c = creatures.load(name)
    cfg = henv.EnvConfig()
    state = jax.jit(lambda k: henv.reset(c, cfg, k)[0])(jax.random.key(0))  # one program
    step = jax.jit(lambda s, d: henv.step(c, cfg, s, d)[0])
    zero = jnp.zeros(c.spec.act_dim)
    for _ in range(round(seconds / cfg.control_dt)):
        state = step(state, zero)
    mass = np.asarray(c.mj_model.body_mass)  # [nbody]
    com = (mass[:, None] * np.asarray(state.data.xipos)).sum(0)[:2] / mass.sum()  # [2]
    points = np.asarray(state.data.site_xpos)[np.asarray(c.spec.foot_site_ids)]  # [n, P, 3]
    lowest = np.take_along_axis(points, points[..., 2:].argmin(axis=1)[:, None], axis=1)[:, 0]
    torso_z = float(state.data.xpos[c.spec.torso_body_id, 2])
    rows = []
    for foot in range(c.spec.n_feet):
        others = np.delete(lowest[:, :2], foot, axis=0)
        margin = float(polygon_margin(com, others))  # signed: < 0 outside
        rows.append(f"| {name} | {foot + 1} | {torso_z:.3f} | {margin > 0} | {margin:.3f} |")
    return rows


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creatures", nargs="+")
    p.add_argument("--seconds", type=float, default=2.0, help="settling time at zero action")
    args = p.parse_args(argv)
    head = "| creature | lifted foot | torso z (m) | COM inside the others' polygon | margin (m) |"
    print(head)
    print("|---|---|---|---|---|")
    for name in args.creatures:
        print("\n".join(probe(name, args.seconds)), flush=True)


if __name__ == "__main__":
    main()
