"""Benchmark: does MJX's Warp physics behave like its JAX physics inside the whole hebijax env?

Shape letters: B lanes (robots), T control steps, A actions, Q = nq qpos entries.

For each creature and policy, every MJX implementation (`--impl`, `creatures.with_physics_impl`
sized for B worlds) resets B robots from the SAME keys (same initial states) and runs
`jit(scan(vmap(hebijax.env.step)))` for T control steps on the SAME actions:
- hold: action 0 every step, i.e. set points at the default pose α (env.step's action is the
  offset d in [δmin, δmax] about α, not a change of the last set point), so the robot should
  stand and settle;
- random: d uniform in [δmin, δmax], one fixed key sequence (`--seed`) shared by every impl.
Per step and lane it records, from the simulator's true state (a diagnostic, so privileged
state is fine): the root body's height (free-joint z), its tilt from vertical (rad, from the
root quaternion, `render.torso_tilt`), fallen (max |roll|, |pitch| of the torso > 1 rad,
`evaluate.FALL_TILT`: the env never terminates, that is the evaluation's fall notion), the mean
|joint position - commanded set point| (rad; set point α + clip(d), clipped to the firmware
limits), the mean |actuator effort| (N·m, the spring torque of the step's last substep,
`data.ctrl`), and whether qpos or qvel holds a NaN.

Tables per creature and policy: per impl the lane means of these averaged over steps [0, 40)
and [40, T) and at the last step, then "warp - jax" rows; the between-lane standard deviation
of the final height and the share of lanes that ever fell (so a warp - jax gap can be set
against the natural spread of the random policy); and the early divergence, before chaos
separates any two trajectories: max over lanes of |qpos_warp - qpos_jax| (all Q entries) and of
the height difference after 1, 5, 10 and 40 control steps.

Warp runs only where `creatures.warp_installed()` and JAX has a CUDA GPU (else a "warp skipped"
line says why; `--warp-cpu` runs it on Warp's CPU back end anyway, slowly, to test this script).

Usage:
    python benchmarks/impl_fidelity.py --creatures daisy4,dog --impl jax,warp --lanes 64 \
        --steps 400 --policies hold,random
    python benchmarks/impl_fidelity.py --creatures daisy4 --lanes 4 --steps 20 --no-write  # CPU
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
import numpy as np
import physics

POLICIES = ("hold", "random")
EARLY = 40  # control steps of the first window (1 s)
DIVERGENCE_STEPS = (1, 5, 10, 40)  # control steps after reset
QUANTITIES = ("height", "tilt", "fallen", "track", "effort", "nan")
HEADERS = [
    "impl",
    "steps",
    "root height m",
    "tilt rad",
    "fallen share",
    "|q - set point| rad",
    "|effort| N·m",
    "NaN share",
]


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creatures", default="daisy4,dog", help="comma-separated creatures")
    p.add_argument("--impl", default="jax,warp", help="MJX implementations, comma-separated")
    p.add_argument("--lanes", type=int, default=64, help="robots B stepped side by side")
    p.add_argument("--steps", type=int, default=400, help="control steps T")
    p.add_argument("--policies", default="hold,random", help=f"comma list of {POLICIES}")
    p.add_argument("--seed", type=int, default=0, help="reset and random-action keys")
    p.add_argument("--terrain", default="flat", help="creatures.load's terrain: flat or pedestals")
    p.add_argument("--h-max", type=float, default=0.0, help="EnvConfig.h_max (pedestals only)")
    p.add_argument(
        "--matmul-precision",
        default="default",
        help="EnvConfig.matmul_precision: 'default' (the shipped env: TF32 on a GPU) or "
        "'highest' (full float32), to tell Warp apart from TF32 in the JAX rows",
    )
    p.add_argument(
        "--warp-cpu", action="store_true", help="run Warp without a GPU (its CPU back end; slow)"
    )
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    return p.parse_args(argv)


def split_list(text: str, allowed, flag: str) -> list[str]:
    items = [i.strip() for i in text.split(",") if i.strip()]
    if not items or any(i not in allowed for i in items):
        raise SystemExit(f"{flag} {text!r}: allowed a comma list of {tuple(allowed)}")
    return items


def policy_actions(creature, policy: str, lanes: int, steps: int, seed: int):
    """[T, B, A] offsets d: zeros (hold) or uniform in [δmin, δmax] (random), from one key."""
    import jax
    import jax.numpy as jnp

    s = creature.spec
    shape = (steps, lanes, s.act_dim)
    if policy == "hold":
        return jnp.zeros(shape, jnp.float32)
    low = jnp.asarray(s.action_low, jnp.float32)  # [A]
    high = jnp.asarray(s.action_high, jnp.float32)  # [A]
    key = jax.random.fold_in(jax.random.key(seed), 1)
    return jax.random.uniform(key, shape, minval=low, maxval=high)


def recorder(creature, config):
    """jit fn(states [B], actions [T, B, A]) -> per-step records, each [T, B] (qpos [T, B, Q])."""
    import jax
    import jax.numpy as jnp

    from hebijax import env as henv
    from hebijax import evaluate

    s = creature.spec
    adr, dof = np.asarray(s.joint_qpos_adr), np.asarray(s.joint_dof_adr)
    act_ids = np.asarray(s.actuator_ids)
    step = jax.vmap(functools.partial(henv.step, creature, config))

    def record(state, info):
        d = state.data
        priv = info["privileged"]
        return {
            "qpos": d.qpos,  # [B, Q]
            "track": jnp.abs(d.qpos[:, adr] - state.actuator.setpoints[:, :, -1]).mean(-1),
            "effort": jnp.abs(d.ctrl[:, act_ids]).mean(-1),
            "fallen": jnp.maximum(jnp.abs(priv["roll"]), jnp.abs(priv["pitch"]))
            > evaluate.FALL_TILT,
            "nan": jnp.isnan(d.qpos).any(-1) | jnp.isnan(d.qvel[:, dof]).any(-1),
        }

    def run(states, actions):
        def body(st, action):
            st, _, _, info = step(st, action)
            return st, record(st, info)

        return jax.lax.scan(body, states, actions)[1]

    return jax.jit(run)


def rollouts(creature, impl: str, config, policies, args):
    """{policy: numpy records} for `impl`, or the reason it was not run (str)."""
    import jax

    from hebijax import creatures
    from hebijax import env as henv
    from hebijax.render import torso_tilt

    b = args.lanes
    if impl == "warp" and args.warp_cpu and jax.default_backend() != "gpu":
        if not creatures.warp_installed():
            return f"not run: {creatures.WARP_INSTALL_HINT}"
        try:
            creature, why = creatures.with_physics_impl(creature, impl, worlds=b), ""
        except ValueError as err:  # the pedestal terrain: refused, as on the GPU path
            return f"not run: {err}"
    else:
        creature, why = physics.sized_for(creature, impl, b)
    if why:
        return why
    keys = jax.random.split(jax.random.key(args.seed), b)  # the same for every impl
    states = jax.jit(jax.vmap(lambda k: henv.reset(creature, config, k)[0]))(keys)
    fn = recorder(creature, config)
    root = creature.spec.root_qpos_adr
    out = {}
    for policy in policies:
        actions = policy_actions(creature, policy, b, args.steps, args.seed)
        start = time.perf_counter()
        rec = jax.tree.map(np.asarray, jax.block_until_ready(fn(states, actions)))
        rec["seconds"] = time.perf_counter() - start  # the first policy's includes the compile
        free = rec["qpos"][..., root : root + 7]  # [T, B, 7] free joint: pos, quat
        rec["height"] = free[..., 2]
        rec["tilt"] = torso_tilt(free.reshape(-1, 7)).reshape(free.shape[:2])
        out[policy] = rec
    return out


def windows(steps: int) -> list[tuple[str, slice]]:
    early = min(EARLY, steps)
    out = [(f"[0, {early})", slice(0, early))]
    if steps > EARLY:
        out.append((f"[{EARLY}, {steps})", slice(EARLY, steps)))
    return out + [("final", slice(steps - 1, steps))]


def summary(rec, steps: int) -> list[tuple[str, list[float]]]:
    """[(window label, [lane mean of each quantity averaged over the window's steps])]."""
    return [
        (label, [float(np.nanmean(rec[q][w].astype(np.float64))) for q in QUANTITIES])
        for label, w in windows(steps)
    ]


def divergence(a, b, steps: int) -> list[list]:
    """Rows: after k control steps, max over lanes of |Δqpos| (all entries) and |Δheight|."""
    rows = []
    for k in [k for k in DIVERGENCE_STEPS if k <= steps]:
        dq = np.abs(a["qpos"][k - 1] - b["qpos"][k - 1]).max()
        dz = np.abs(a["height"][k - 1] - b["height"][k - 1]).max()
        rows.append([k, float(dq), float(dz)])
    return rows


def spread(rec) -> list[float]:
    """[between-lane std of the final height m, share of lanes that ever fell, ever NaN]."""
    return [
        float(np.std(rec["height"][-1])),
        float(rec["fallen"].any(0).mean()),
        float(rec["nan"].any(0).mean()),
    ]


def section(name: str, policy: str, runs: dict, steps: int) -> str:
    """Markdown of one creature and policy: summary, warp - jax, spread and divergence tables."""
    done = {impl: r[policy] for impl, r in runs.items() if not isinstance(r, str)}
    rows = []
    sums = {impl: summary(rec, steps) for impl, rec in done.items()}
    for impl, sm in sums.items():
        rows += [[impl, label, *vals] for label, vals in sm]
    if "jax" in sums and "warp" in sums:
        for (label, w), (_, j) in zip(sums["warp"], sums["jax"], strict=True):
            rows.append(["warp - jax", label, *[a - b for a, b in zip(w, j, strict=True)]])
    for impl, why in runs.items():
        if isinstance(why, str):
            rows.append([impl, why, "", "", "", "", "", ""])
    out = f"### {name}, {policy}\n\n" + common.markdown_table(HEADERS, rows)
    heads = ["impl", "lane std of final height m", "lanes ever fallen", "lanes ever NaN", "run s"]
    spreads = [[impl, *spread(rec), rec["seconds"]] for impl, rec in done.items()]
    out += "\n" + common.markdown_table(heads, spreads)
    if "jax" in done and "warp" in done:
        heads = ["after control steps", "max lanes |qpos warp - jax|", "max lanes |Δ height| m"]
        out += "\n" + common.markdown_table(heads, divergence(done["warp"], done["jax"], steps))
    return out


def main(argv=None) -> None:
    args = parse(argv)
    with contextlib.redirect_stdout(io.StringIO()):  # mjx prints a "Failed to import warp" notice
        from hebijax import creatures
        from hebijax import env as henv
    impls = split_list(args.impl, creatures.PHYSICS_IMPLS, "--impl")
    policies = split_list(args.policies, POLICIES, "--policies")
    if args.lanes < 1 or args.steps < 1:
        raise SystemExit("--lanes and --steps must be >= 1")
    try:  # the shipped env (training's default, no randomisation) at this matmul precision
        config = henv.EnvConfig(matmul_precision=args.matmul_precision, h_max=args.h_max)
    except ValueError as err:
        raise SystemExit(f"--matmul-precision / --h-max: {err}") from None
    parts = []
    for name in [c.strip() for c in args.creatures.split(",") if c.strip()]:
        try:
            creature = creatures.load(name, terrain=args.terrain)
        except ValueError as err:
            raise SystemExit(f"--creatures {name!r} / --terrain {args.terrain!r}: {err}") from None
        runs = {}
        for impl in impls:
            runs[impl] = rollouts(creature, impl, config, policies, args)
            if isinstance(runs[impl], str):
                print(f"{name}: {impl} skipped: {runs[impl]}", flush=True)
        for policy in policies:
            parts.append(section(name, policy, runs, args.steps))
            print(parts[-1], flush=True)
    body = (
        f"B = {args.lanes} lanes reset from the same keys (seed {args.seed}) for every MJX "
        f"implementation, on terrain {args.terrain!r} (h_max {args.h_max} m), then T = "
        f"{args.steps} control steps of "
        "`jit(scan(vmap(env.step)))` "
        "(10 physics substeps each, the shipped EnvConfig with matmul_precision="
        f"{args.matmul_precision!r}: no randomisation, so under hold "
        "every lane is the same robot) on the same actions: hold = offset 0 (set points at the "
        "default pose), random = uniform in [δmin, δmax] from one key shared by the impls. "
        "Quantities are true-state lane means averaged over the steps of each window: root "
        "height (free-joint z), tilt from vertical (root quaternion), fallen share (max "
        "|roll|, |pitch| > 1 rad, the evaluation's fall notion), mean |joint position - "
        "commanded set point|, mean |spring effort| of the last substep, NaN share. The spread "
        "table gives the between-lane std of the final height (the random policy's natural "
        "spread, against which a warp - jax gap can be judged); the divergence table the max "
        "over lanes of |qpos warp - qpos jax| and of the height difference after k steps, "
        "before chaos separates the trajectories. Run s: wall time of the whole rollout, the "
        "first policy's including its compile. Under hold the robots crouch in their first "
        "~0.5 s (the soft position loops sag under the load: Dog 0.37 -> 0.27 m, Daisy4 0.15 "
        "-> 0.08 m on JAX), so [0, 40) is mostly that transient. The shipped model's solver has "
        "opt.iterations 4, ls_iterations 8 and tolerance 1e-8: MJX-JAX stops at those caps "
        "silently, MuJoCo Warp prints a warning when it does.\n\n" + "\n".join(parts)
    )
    common.emit(
        "MJX Warp vs JAX physics fidelity under the env (impl_fidelity.py)", body, args.no_write
    )


if __name__ == "__main__":
    main()
