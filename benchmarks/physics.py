"""Benchmark: physics throughput per creature and batch, MJX (JAX, Warp if installed) vs CPU MuJoCo.

Shape letters: B batch of robots, T control steps per timed call, A actions.

For each creature and batch B, on whatever device JAX has:
- env: `jit(scan(vmap(hebijax.env.step)))` over T control steps with uniform random actions in
  [δmin, δmax] (the whole env: HEBI actuator model at every substep, sensors, estimates). Reports
  env steps/s (B·T / run time) and physics steps/s (env steps/s × n_substeps).
- mjx.step: `jit(scan(vmap(mjx.step)))` over T·n_substeps raw physics steps of the same model
  (ctrl 0, no actuator model), physics steps/s.
- warp: the same raw loop on MJX's Warp implementation, sized for B worlds
  (`creatures.with_physics_impl`), on a CUDA GPU with `warp` installed; else the row says why it
  was not run.
- `--impl jax,warp`: the env rows for each MJX implementation (`creatures.with_physics_impl`,
  sized for B worlds); the Warp row is labelled "env (hebijax.env.step, warp)". Default: jax.
- MuJoCo C: `mujoco.mj_step` on one CPU thread for the same model (single-robot baseline).
Compile time (trace+lower, XLA compile) is reported apart from run time (median of --reps calls,
each blocked with block_until_ready).

Variants (speed experiments; each row then differs from the shipped model, and the section says
how): `--opt iterations=2 --opt ls_iterations=4` sets `MjModel.opt` fields before `mjx.put_model`;
`--substeps 5` runs 5 physics steps of 5 ms per 25 ms control step instead of 10 of 2.5 ms.

Usage:
    python benchmarks/physics.py --creatures daisy4,florence --batch 1,8,64,512,4096 --steps 100
    python benchmarks/physics.py --creatures daisy4 --batch 1,4 --steps 10 --reps 1   # CPU smoke
Appends a dated section to benchmarks/RESULTS.md (card, versions, date, command) unless
--no-write.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
import time

import common


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creatures", default="daisy4,florence", help="comma-separated creatures")
    p.add_argument("--batch", type=common.ints, default="1,8,64,512,4096", help="batch sizes B")
    p.add_argument("--steps", type=int, default=100, help="control steps T per timed call")
    p.add_argument("--reps", type=int, default=3, help="timed calls (median)")
    p.add_argument("--mjc-steps", type=int, default=20000, help="physics steps of the C baseline")
    p.add_argument("--skip-raw", action="store_true", help="skip the raw mjx.step rows")
    p.add_argument(
        "--opt", action="append", default=[], metavar="FIELD=VALUE", help="MjModel.opt override"
    )
    p.add_argument("--substeps", type=int, default=None, help="physics steps per control step")
    p.add_argument("--impl", default="jax", help="env rows' MJX implementations: jax, warp or both")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    return p.parse_args(argv)


def env_rollout(creature, config, steps: int):
    """jit fn(states [B], key) -> states: T env steps of every robot with random actions."""
    import jax
    import jax.numpy as jnp

    from hebijax import env as henv

    low = jnp.asarray(creature.spec.action_low, jnp.float32)  # [A]
    high = jnp.asarray(creature.spec.action_high, jnp.float32)  # [A]
    step = jax.vmap(functools.partial(henv.step, creature, config))

    def run(states, key):
        def body(s, k):
            b = jax.tree.leaves(s)[0].shape[0]
            action = jax.random.uniform(k, (b, low.shape[0]), minval=low, maxval=high)  # [B, A]
            s, _, _, _ = step(s, action)
            return s, None

        states, _ = jax.lax.scan(body, states, jax.random.split(key, steps))
        return states

    return jax.jit(run, donate_argnums=0)


def raw_rollout(model, steps: int):
    """jit fn(data [B]) -> data: `steps` raw mjx.step calls of every robot."""
    import jax
    from mujoco import mjx

    step = jax.vmap(lambda d: mjx.step(model, d))
    return jax.jit(lambda d: jax.lax.fori_loop(0, steps, lambda _, x: step(x), d), donate_argnums=0)


def timed(fn, args_fn, reps: int) -> tuple[float, float, float]:
    """(trace+lower s, compile s, median run s) of fn at fresh args from args_fn(), after one
    untimed call: a program's first call also loads MuJoCo Warp's modules and captures its CUDA
    graphs (before session 39 that call was timed, and with --reps 2 the median was it)."""
    import jax

    compiled, lower_s, compile_s = common.aot_compile(fn, *args_fn())
    jax.block_until_ready(compiled(*args_fn()))  # warm-up, untimed
    times = []
    for _ in range(reps):
        args = args_fn()
        jax.block_until_ready(args)
        start = time.perf_counter()
        jax.block_until_ready(compiled(*args))
        times.append(time.perf_counter() - start)
    return lower_s, compile_s, sorted(times)[len(times) // 2]


def env_config(args):
    from hebijax import env as henv

    config = henv.EnvConfig()
    return config if args.substeps is None else henv.EnvConfig(n_substeps=args.substeps)


def variant(creature, args):
    """The creature with --opt fields and the --substeps time step applied (a private model)."""
    from hebijax import configs, creatures

    timestep = env_config(args).control_dt / args.substeps if args.substeps else None
    try:
        opt = configs.parse_physics_opt(",".join(args.opt))
    except configs.ConfigError as err:
        raise SystemExit(f"--opt: {err}") from None
    return creatures.with_physics(creature, timestep=timestep, opt=opt)


def bench_env(creature, b: int, args, impl: str = "jax") -> list:
    import jax

    from hebijax import env as henv

    config = env_config(args)
    label = "env (hebijax.env.step)" if impl == "jax" else f"env (hebijax.env.step, {impl})"
    creature, why = sized_for(creature, impl, b)
    if why:
        return [creature.spec.name, label, b, why, "", "", "", "", ""]
    keys = jax.random.split(jax.random.key(0), b)
    reset = jax.jit(jax.vmap(lambda k: henv.reset(creature, config, k)[0]))
    states = jax.block_until_ready(reset(keys))
    fn = env_rollout(creature, config, args.steps)
    copy = lambda: (jax.tree.map(lambda x: x.copy(), states), jax.random.key(1))  # noqa: E731
    lower_s, compile_s, run_s = timed(fn, copy, args.reps)
    env_rate = b * args.steps / run_s
    return [
        creature.spec.name,
        label,
        b,
        env_rate,
        env_rate * config.n_substeps,
        lower_s,
        compile_s,
        run_s,
        finite_lanes(fn(*copy())),
    ]


def finite_lanes(states) -> str:
    """'all B' when every robot's qpos and qvel after the rollout are finite, else 'NaN in k of
    B' (a blow-up that a rate alone would hide)."""
    import jax.numpy as jnp
    import numpy as np

    data = states.data
    ok = np.asarray(jnp.isfinite(data.qpos).all(axis=-1) & jnp.isfinite(data.qvel).all(axis=-1))
    return f"all {ok.size}" if ok.all() else f"NaN in {int((~ok).sum())} of {ok.size}"


def sized_for(creature, impl: str, b: int):
    """(the creature on `impl` sized for `b` worlds, "") or (creature, why the row is not run):
    Warp's kernels need a CUDA GPU, and Warp itself may not be installed."""
    import jax

    from hebijax import creatures

    if impl == "warp" and jax.default_backend() != "gpu":
        return creature, f"not run: Warp needs a CUDA GPU (JAX backend: {jax.default_backend()})"
    try:
        return creatures.with_physics_impl(creature, impl, worlds=b), ""
    except (RuntimeError, ValueError) as err:
        return creature, f"not run: {str(err)[:80]}"


def bench_raw(creature, b: int, args, impl: str) -> list:
    import jax
    import jax.numpy as jnp

    n_sub = env_config(args).n_substeps
    name, label = creature.spec.name, f"raw mjx.step ({impl})"
    creature, why = sized_for(creature, impl, b)
    if why:
        return [name, label, b, why, "", "", "", "", ""]
    data = creature.make_data().replace(qpos=jnp.asarray(creature.spec.init_qpos, jnp.float32))
    batch = lambda: (jax.tree.map(lambda x: jnp.broadcast_to(x, (b, *x.shape)).copy(), data),)  # noqa: E731
    model = creature.mjx_model
    lower_s, compile_s, run_s = timed(raw_rollout(model, args.steps * n_sub), batch, args.reps)
    rate = b * args.steps * n_sub / run_s
    return [name, label, b, "", rate, lower_s, compile_s, run_s, ""]


def bench_mujoco_c(creature, steps: int) -> list:
    import mujoco
    import numpy as np

    m = creature.mj_model
    d = mujoco.MjData(m)
    d.qpos[:] = np.asarray(creature.spec.init_qpos)
    mujoco.mj_step(m, d, 100)
    start = time.perf_counter()
    mujoco.mj_step(m, d, steps)
    run_s = time.perf_counter() - start
    label = "MuJoCo C mj_step, 1 thread"
    return [creature.spec.name, label, 1, "", steps / run_s, "", "", run_s, ""]


HEADERS = [
    "creature",
    "what",
    "B",
    "env steps/s",
    "physics steps/s",
    "trace+lower s",
    "XLA compile s",
    "run s (median)",
    "finite lanes",
]


def main(argv=None) -> None:
    args = parse(argv)
    with contextlib.redirect_stdout(io.StringIO()):  # mjx prints a "Failed to import warp" notice
        from hebijax import creatures
    rows = []
    impls = [i.strip() for i in args.impl.split(",") if i.strip()]
    if not impls or any(i not in creatures.PHYSICS_IMPLS for i in impls):
        raise SystemExit(f"--impl {args.impl!r}: allowed a comma list of {creatures.PHYSICS_IMPLS}")
    for name in [c.strip() for c in args.creatures.split(",") if c.strip()]:
        creature = variant(creatures.load(name), args)
        rows.append(bench_mujoco_c(creature, args.mjc_steps))
        print(common.markdown_table(HEADERS, rows[-1:]).splitlines()[-1], flush=True)
        for b in args.batch:
            runs = [bench_env(creature, b, args, impl) for impl in impls]
            if not args.skip_raw:
                runs += [bench_raw(creature, b, args, "jax"), bench_raw(creature, b, args, "warp")]
            for row in runs:
                rows.append(row)
                print(common.markdown_table(HEADERS, [row]).splitlines()[-1], flush=True)
    n_sub = env_config(args).n_substeps
    changed = ", ".join([*args.opt, *([f"substeps={n_sub}"] if args.substeps else [])])
    body = (
        (f"VARIANT (not the shipped model): {changed}.\n\n" if changed else "")
        + f"T = {args.steps} control steps per timed call (x n_substeps = {n_sub} physics steps "
        "each), "
        f"median of {args.reps} calls after an AOT compile; random actions uniform in "
        "[δmin, δmax]; raw mjx.step rows: ctrl 0, no actuator model. Physics steps/s of the env "
        f"rows = env steps/s x {n_sub}.\n\n" + common.markdown_table(HEADERS, rows)
    )
    common.emit("Physics throughput per creature and batch", body, args.no_write)


if __name__ == "__main__":
    main()
