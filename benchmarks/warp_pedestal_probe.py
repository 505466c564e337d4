"""Probe: does MJX's Warp implementation collide with moved pedestals as its JAX one does?

Daisy4 on the pedestal terrain (heights U(0, 0.15 m) per lane, `EnvConfig.h_max`), its root
moved from the flat start pad to (2, 2) m, 0.2 m higher, then 30 control steps at action 0 (set
points at the default pose). Prints the root height after 1, 10 and 30 steps per lane and impl:
a robot that lands on its lane's pedestals rests above the flat terrain's ~0.08 m, at a height
that differs per lane; one that sees no pedestal sinks to the floor. Warp needs `warp-lang`;
on a machine without a CUDA GPU it runs on Warp's CPU back end (slow: ~30 s here).
`creatures.with_physics_impl` refuses Warp on the pedestal terrain because of what this shows;
the probe builds its Warp model around that refusal.

Usage:
    python benchmarks/warp_pedestal_probe.py            # jax and warp
    python benchmarks/warp_pedestal_probe.py --impl jax
"""

from __future__ import annotations

import argparse
import dataclasses
import functools


def warp_model_anyway(creature, lanes: int):
    """The pedestal creature on Warp, past `with_physics_impl`'s refusal: the midphase flag
    cleared (Warp refuses it), built as a flat-terrain creature, then given its spec back."""
    import copy

    import mujoco

    from hebijax import creatures

    m = copy.deepcopy(creature.mj_model)
    m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)
    as_flat = dataclasses.replace(
        creature, mj_model=m, spec=dataclasses.replace(creature.spec, terrain="flat")
    )
    warp = creatures.with_physics_impl(as_flat, "warp", worlds=lanes)
    return dataclasses.replace(warp, mj_model=creature.mj_model, spec=creature.spec)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--impl", default="jax,warp", help="comma list of jax, warp")
    args = p.parse_args(argv)
    import jax
    import jax.numpy as jnp
    import numpy as np

    from hebijax import creatures
    from hebijax import env as henv

    lanes, shipped = 2, creatures.load("daisy4", terrain="pedestals")
    config = henv.EnvConfig(h_max=0.15)
    root = shipped.spec.root_qpos_adr
    for impl in [i.strip() for i in args.impl.split(",") if i.strip()]:
        c = shipped if impl == "jax" else warp_model_anyway(shipped, lanes)
        keys = jax.random.split(jax.random.key(3), lanes)
        reset = jax.vmap(functools.partial(henv.reset, c, config))
        state = jax.jit(reset)(keys)[0]
        q = state.data.qpos  # [B, Q]
        q = q.at[:, root].set(2.0).at[:, root + 1].set(2.0).at[:, root + 2].add(0.2)
        state = state.replace(data=state.data.replace(qpos=q))
        step = jax.jit(jax.vmap(functools.partial(henv.step, c, config)))
        zero = jnp.zeros((lanes, c.spec.act_dim))
        heights = []
        for _ in range(30):
            state = step(state, zero)[0]
            heights.append(np.asarray(state.data.qpos[:, root + 2]))  # [B]
        print(
            f"{impl}: root height per lane after 1 / 10 / 30 steps (m): "
            f"{heights[0].round(3)} / {heights[9].round(3)} / {heights[29].round(3)}",
            flush=True,
        )


if __name__ == "__main__":
    main()
