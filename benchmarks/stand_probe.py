"""Probe: torso height of a creature held at zero action for 10 s, shipped model vs --substeps.

A fidelity check for speed variants of the physics (`physics.py --substeps N`): the same robot,
the same zero action (set-points at the default pose), sampled every 2.5 s; NaN is reported.
The ms per step it prints is host wall time of a jitted single-robot step (noisy on a shared CPU;
use `physics.py` for speed).

Usage:
    python benchmarks/stand_probe.py daisy4 florence --substeps 5
"""

from __future__ import annotations

import argparse
import time

import physics


def probe(name: str, substeps: int | None) -> str:
    import jax
    import jax.numpy as jnp

    from hebijax import creatures
    from hebijax import env as henv

    args = argparse.Namespace(opt=[], substeps=substeps)
    c = physics.variant(creatures.load(name), args)
    cfg = physics.env_config(args)
    state = jax.jit(lambda k: henv.reset(c, cfg, k)[0])(jax.random.key(0))  # one program
    step = jax.jit(lambda s, d: henv.step(c, cfg, s, d)[0])
    zero = jnp.zeros(c.spec.act_dim)
    state = jax.block_until_ready(step(state, zero))  # compile
    heights, start = [], time.perf_counter()
    for t in range(400):
        state = step(state, zero)
        if t % 100 == 99:
            heights.append(round(float(state.data.xpos[c.spec.torso_body_id, 2]), 4))
    ms = 1e3 * (time.perf_counter() - start) / 400
    nan = bool(jnp.isnan(state.data.qpos).any())
    return f"| {name} | {cfg.n_substeps} | {heights} | {nan} | {ms:.2f} |"


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("creatures", nargs="+")
    p.add_argument("--substeps", type=int, default=5, help="the variant's physics steps per step")
    args = p.parse_args(argv)
    print("| creature | substeps | torso z (m) at 2.5 / 5 / 7.5 / 10 s | NaN | host ms / step |")
    print("|---|---|---|---|---|")
    for name in args.creatures:
        for substeps in (None, args.substeps):
            print(probe(name, substeps), flush=True)


if __name__ == "__main__":
    main()
