"""Probe: torso height of a creature held at zero action, shipped model vs a physics variant.

A fidelity check for speed variants of the physics (`physics.py --substeps N`, `--opt
FIELD=VALUE`): the same robot, the same zero action (set-points at the default pose) for
--seconds (default 10), sampled at four even times; NaN is reported. A slow creep of the feet
under the static load (Finding 1 of docs/results/README.md) shows as a falling height.
The ms per step it prints is host wall time of a jitted single-robot step (noisy on a shared CPU;
use `physics.py` for speed).

Usage:
    python benchmarks/stand_probe.py daisy4 florence --substeps 5
    python benchmarks/stand_probe.py daisy4 florence --substeps 10 --opt tolerance=1e-4 --seconds 20
"""

from __future__ import annotations

import argparse
import time

import physics


def probe(name: str, substeps: int | None, opt: list[str], seconds: float) -> str:
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv

    args = argparse.Namespace(opt=opt, substeps=substeps)
    c = physics.variant(creatures.load(name), args)
    cfg = physics.env_config(args)
    state = jax.jit(lambda k: henv.reset(c, cfg, k)[0])(jax.random.key(0))  # one program
    step = jax.jit(lambda s, d: henv.step(c, cfg, s, d)[0])
    zero = jnp.zeros(c.spec.act_dim)
    state = jax.block_until_ready(step(state, zero))  # compile
    steps = round(seconds / cfg.control_dt)
    heights, start = [], time.perf_counter()
    for t in range(steps):
        state = step(state, zero)
        if (t + 1) % (steps // 4) == 0:
            heights.append(round(float(state.data.xpos[c.spec.torso_body_id, 2]), 4))
    ms = 1e3 * (time.perf_counter() - start) / steps
    nan = bool(jnp.isnan(state.data.qpos).any())
    what = f"{cfg.n_substeps}" + (f", {','.join(opt)}" if opt else "")
    return f"| {name} | {what} | {heights} | {nan} | {ms:.2f} |"


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creatures", nargs="+")
    p.add_argument("--substeps", type=int, default=5, help="the variant's physics steps per step")
    p.add_argument(
        "--opt", action="append", default=[], metavar="FIELD=VALUE", help="variant MjModel.opt"
    )
    p.add_argument("--seconds", type=float, default=10.0, help="how long each robot stands")
    args = p.parse_args(argv)
    quarters = " / ".join(f"{args.seconds * q / 4:g}" for q in range(1, 5))
    print(f"| creature | variant | torso z (m) at {quarters} s | NaN | host ms / step |")
    print("|---|---|---|---|---|")
    for name in args.creatures:
        print(probe(name, None, [], args.seconds), flush=True)
        print(probe(name, args.substeps, args.opt, args.seconds), flush=True)


if __name__ == "__main__":
    main()
