"""Benchmark: SAC-X learner update time vs number of lanes E (vmapped), on whatever device JAX has.

One "update" is one `agent.learner_update` for every lane at once (jax.vmap over E): sample B
segments of L steps, Retrace targets for all K intentions with N target-policy samples for V', the
critic and SVG(0) policy gradients, two Adam steps, the target update. The replay of each lane is
filled with random data (the cost of an update does not depend on what is in it); the environment
is a synthetic `EnvFns` with the seed's sizes (no MJX), so only the learner is timed.

Usage:
    python benchmarks/learner.py --lanes 1,8,32,128            # seed-size networks
    python benchmarks/learner.py --lanes 1,8 --tiny --no-write # quick smoke run
    python benchmarks/learner.py --lanes 1,128 --cost-only     # FLOP and byte counts only
    python benchmarks/learner.py --breakdown                   # one lane's matmuls by shape
Prints a table and (unless --no-write) appends a dated section to benchmarks/RESULTS.md with the
device kind, the jax/flax/optax versions and the exact command.

FLOP/s: the matmul FLOPs of one update counted from its jaxpr (`matmul_flops`: 2 x M x N x K
for every dot_general, a scan's body times its length), divided by the measured time per
update, against the card's matmul rate measured in the same run (a chain of square float32
matmuls, n = --matmul-n, at the default precision that the learner uses, and at "highest"). On
GPUs the default float32 precision may use TF32. The jaxpr count depends only on the sizes, so
it is the same on every card and exactly linear in E. XLA's own count (`cost_analysis()
["flops"]`) is printed beside it, but it is not a measure of the work: for the same program it
varies with the backend and its kernel choices (the GPU's was half the CPU's at E = 1, and 1170
or 1750 GFLOP at E = 128 on two compiles of jax 0.11.2).

What bounds it: XLA's count of the bytes one update moves (`cost_analysis()["bytes accessed"]`,
every fused kernel's operands and outputs) gives its arithmetic intensity (jaxpr matmul FLOPs
per XLA byte). With
the card's memory rate measured in the same run (a streaming elementwise kernel over
--stream-mb MiB), the roofline bound is min(matmul rate, intensity x memory rate): an update far
under its roofline is bound by launches and latency, one near it by that resource.
`--cost-only` prints the counts per lane count without timing anything (cheap on a CPU).
"""

import argparse
import dataclasses
import datetime
import pathlib
import platform
import shlex
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np

from hebijax import replay as rb
from hebijax.sacx import agent
from hebijax.sacx.types import EnvFns

RESULTS = pathlib.Path(__file__).resolve().parent / "RESULTS.md"


def synthetic_env(obs_dim: int, act_dim: int, num_tasks: int) -> EnvFns:
    """A trivially cheap env with the requested sizes (state = obs; rewards = mean |obs|)."""

    def reset(key):
        obs = jax.random.normal(key, (obs_dim,))
        return obs, obs

    def step(state, action):
        obs = jnp.tanh(state + jnp.mean(action))
        return obs, obs, jnp.full((num_tasks,), jnp.mean(jnp.abs(obs))), {}

    return EnvFns(reset, step, obs_dim, act_dim, num_tasks, 800, 400)


def filled_state(config: agent.AgentConfig, env: EnvFns, lanes: int) -> agent.TrainState:
    """Initial lanes whose replays are full of random segments."""
    state = agent.init(config, env, jax.random.split(jax.random.key(0), lanes))
    data = state.replay.data
    leaves, treedef = jax.tree.flatten(data)
    keys = jax.random.split(jax.random.key(1), len(leaves))
    filled = [
        jax.random.normal(k, x.shape).astype(x.dtype)
        if jnp.issubdtype(x.dtype, jnp.floating)
        else x
        for k, x in zip(keys, leaves, strict=True)
    ]
    segments = rb.capacity_segments(jax.tree.map(lambda x: x[0], state.replay))
    replay = state.replay.replace(
        data=jax.tree.unflatten(treedef, filled),
        committed=jnp.full((lanes,), segments, jnp.int32),
    )
    return state.replace(replay=replay)


def make_updates(config: agent.AgentConfig, env: EnvFns, num_updates: int):
    """Jitted fn(state) -> state running `num_updates` vmapped learner updates."""
    parts = agent.build(config, env)

    def run(state):
        body = lambda _, s: jax.vmap(lambda x: agent.learner_update(parts, x)[0])(s)
        return jax.lax.fori_loop(0, num_updates, body, state)

    return jax.jit(run, donate_argnums=0)


def update_cost(config: agent.AgentConfig, env: EnvFns, state: agent.TrainState) -> dict:
    """Counts for ONE vmapped update of all lanes (no loop: nothing under-counted): the jaxpr's
    matmul FLOPs ("matmul_flops") and XLA's {"flops", "bytes"} (nan where the backend does not
    report one)."""
    parts = agent.build(config, env)
    traced = jax.jit(jax.vmap(lambda x: agent.learner_update(parts, x)[0])).trace(state)
    cost = traced.lower().compile().cost_analysis()  # one trace for both counts
    cost = (cost[0] if isinstance(cost, list | tuple) else cost) or {}
    nan = float("nan")
    return {
        "matmul_flops": _jaxpr_matmul_flops(traced.jaxpr.jaxpr),
        "flops": float(cost.get("flops", nan)),
        "bytes": float(cost.get("bytes accessed", nan)),
    }


def _dot_flops(eqn) -> float:
    """2 x (batch) x (lhs free) x (rhs free) x (contracted) of one dot_general equation."""
    lhs, rhs = (v.aval for v in eqn.invars)
    (lhs_contract, _), (lhs_batch, _) = eqn.params["dimension_numbers"]
    shared = np.prod([lhs.shape[i] for i in (*lhs_contract, *lhs_batch)])
    return 2.0 * float(np.prod(lhs.shape)) * float(np.prod(rhs.shape)) / float(shared)


def _walk_dots(jaxpr, visit, scale: float = 1.0) -> None:
    """visit(eqn, flops) for every dot_general that one run of `jaxpr` executes: a scan's body
    `length` times, a cond's dearest branch (an upper bound for one call), sub-jaxprs of jit,
    custom_jvp/vjp, remat... once. A while loop holding matmuls is refused (trip count unknown)."""
    for eqn in jaxpr.eqns:
        name = eqn.primitive.name
        if name == "dot_general":
            visit(eqn, scale * _dot_flops(eqn))
        elif name == "scan":
            _walk_dots(eqn.params["jaxpr"].jaxpr, visit, scale * eqn.params["length"])
        elif name == "cond":
            branches = [b.jaxpr for b in eqn.params["branches"]]
            _walk_dots(max(branches, key=_jaxpr_matmul_flops), visit, scale)
        elif name == "while":
            parts = (eqn.params[k].jaxpr for k in ("cond_jaxpr", "body_jaxpr"))
            if sum(map(_jaxpr_matmul_flops, parts)):
                raise ValueError("matmul_flops: a while loop holds matmuls, trip count unknown")
        else:
            for value in eqn.params.values():
                sub = getattr(value, "jaxpr", value)
                if hasattr(sub, "eqns"):
                    _walk_dots(sub, visit, scale)


def _jaxpr_matmul_flops(jaxpr) -> float:
    flops: list[float] = []
    _walk_dots(jaxpr, lambda _, f: flops.append(f))
    return sum(flops)


def matmul_flops(fn, *args) -> float:
    """Matmul FLOPs of one call of fn(*args), counted from its jaxpr (card-independent)."""
    return _jaxpr_matmul_flops(jax.make_jaxpr(fn)(*args).jaxpr)


def matmul_breakdown(fn, *args) -> dict[str, float]:
    """Matmul FLOPs of one call of fn(*args) by operand shapes ("[lhs] x [rhs]"), dearest first."""
    tally: dict[str, float] = {}

    def visit(eqn, flops):
        key = " x ".join(str(list(v.aval.shape)) for v in eqn.invars)
        tally[key] = tally.get(key, 0.0) + flops

    _walk_dots(jax.make_jaxpr(fn)(*args).jaxpr, visit)
    return dict(sorted(tally.items(), key=lambda kv: -kv[1]))


def matmul_rate(n: int, precision: str, chain: int = 8, reps: int = 3) -> float:
    """Measured FLOP/s of `chain` dependent [n, n] x [n, n] float32 matmuls at `precision`."""

    @jax.jit
    def run(a, b):
        def body(_, x):
            return jnp.tanh(jnp.matmul(x, b, precision=precision))  # tanh: keeps values bounded

        return jax.lax.fori_loop(0, chain, body, a)

    a = jax.random.normal(jax.random.key(0), (n, n), jnp.float32) / np.sqrt(n)
    b = jax.random.normal(jax.random.key(1), (n, n), jnp.float32) / np.sqrt(n)
    jax.block_until_ready(run(a, b))
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        jax.block_until_ready(run(a, b))
        times.append(time.perf_counter() - t0)
    return 2.0 * n**3 * chain / float(np.median(times))


def memory_rate(mib: int, reps: int = 5, passes: int = 8) -> float:
    """Measured bytes/s of a streaming elementwise kernel: `passes` dependent passes that each read
    and write `mib` MiB of float32 in place (one jitted loop, the buffer donated: no allocation
    and one host sync per `passes`, so launch and timer overheads are spread over them)."""
    run = jax.jit(
        lambda v: jax.lax.fori_loop(0, passes, lambda _, x: x * 1.0001 + 1e-4, v),
        donate_argnums=0,
    )
    x = jax.block_until_ready(run(jnp.ones((mib * 2**20 // 4,), jnp.float32)))
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        x = jax.block_until_ready(run(x))
        times.append(time.perf_counter() - t0)
    return 2.0 * passes * x.nbytes / float(np.median(times))


def roofline(row: dict, matmul: float, memory: float) -> float:
    """The FLOP/s an update of this row's arithmetic intensity can reach: min(matmul rate,
    intensity x memory rate)."""
    return min(matmul, row["flop_per_byte"] * memory)


def time_lanes(config, env, lanes: int, num_updates: int, reps: int) -> dict[str, float]:
    state = filled_state(config, env, lanes)
    counts = cost_fields(update_cost(config, env, state))
    flops = counts["matmul_gflop_per_update"] * 1e9
    run = make_updates(config, env, num_updates)
    t0 = time.perf_counter()
    state = jax.block_until_ready(run(state))
    compile_s = time.perf_counter() - t0
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        state = jax.block_until_ready(run(state))
        times.append((time.perf_counter() - t0) / num_updates)
    per_update = float(np.median(times))
    return {
        "lanes": lanes,
        "compile_s": compile_s,
        "update_ms": 1e3 * per_update,
        "per_lane_ms": 1e3 * per_update / lanes,
        "lane_updates_per_s": lanes / per_update,
        **counts,
        "tflops": flops / per_update / 1e12,
    }


def cost_fields(cost: dict) -> dict[str, float]:
    """A row's count columns from `update_cost` output."""
    return {
        "matmul_gflop_per_update": cost["matmul_flops"] / 1e9,
        "gflop_per_update": cost["flops"] / 1e9,
        "gb_per_update": cost["bytes"] / 1e9,
        "flop_per_byte": cost["matmul_flops"] / cost["bytes"],
    }


def cost_lanes(config, env, lanes: int) -> dict[str, float]:
    """The counts for one update of `lanes` lanes, nothing timed."""
    return {
        "lanes": lanes,
        **cost_fields(update_cost(config, env, filled_state(config, env, lanes))),
    }


def breakdown_table(config, env, top: int = 12) -> str:
    """One lane's update: its `top` dearest matmul shapes, their GFLOP and share, and the rest."""
    parts = agent.build(config, env)
    one = jax.tree.map(lambda x: x[0], filled_state(config, env, 1))
    tally = matmul_breakdown(lambda s: agent.learner_update(parts, s)[0], one)
    total = sum(tally.values())
    lines = ["| operands (lhs x rhs) | GFLOP | share % |", "|---|---:|---:|"]
    items = list(tally.items())
    for key, flops in items[:top]:
        lines.append(f"| {key} | {flops / 1e9:.3f} | {100 * flops / total:.1f} |")
    rest, others = sum(f for _, f in items[top:]), max(len(items) - top, 0)
    lines.append(f"| {others} other shapes | {rest / 1e9:.3f} | {100 * rest / total:.1f} |")
    lines.append(f"| all ({len(items)} shapes) | {total / 1e9:.3f} | 100 |")
    return "\n".join(lines)


def cost_table(rows: list[dict[str, float]]) -> str:
    lines = [
        "| E lanes | matmul GFLOP / update (jaxpr) | GFLOP / update (XLA) | GB / update (XLA) "
        "| FLOP / byte |"
    ]
    lines.append("|---:|---:|---:|---:|---:|")
    for r in rows:
        lines.append(
            f"| {r['lanes']} | {r['matmul_gflop_per_update']:.4g} | {r['gflop_per_update']:.3g} | "
            f"{r['gb_per_update']:.3g} | {r['flop_per_byte']:.3g} |"
        )
    return "\n".join(lines)


def table(rows: list[dict[str, float]], peak: dict[str, float] | None = None) -> str:
    """`peak`: {"default", "highest"} matmul FLOP/s and "memory" bytes/s, measured this run."""
    head = (
        "| E lanes | ms / update (all lanes) | ms / lane-update | lane-updates / s | compile s "
        "| matmul GFLOP / update (jaxpr) | GFLOP / update (XLA) | GB / update (XLA) "
        "| FLOP / byte | achieved matmul TFLOP/s | % of matmul rate (default / highest) "
        "| % of roofline (default) |"
    )
    lines = [head, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        pct = roof = "n/a"
        if peak:
            rate = r["tflops"] * 1e12
            pct = " / ".join(f"{100 * rate / peak[k]:.1f}" for k in ("default", "highest"))
            roof = f"{100 * rate / roofline(r, peak['default'], peak['memory']):.1f}"
        lines.append(
            f"| {r['lanes']} | {r['update_ms']:.2f} | {r['per_lane_ms']:.3f} | "
            f"{r['lane_updates_per_s']:.1f} | {r['compile_s']:.1f} | "
            f"{r['matmul_gflop_per_update']:.4g} | {r['gflop_per_update']:.3g} | "
            f"{r['gb_per_update']:.3g} | "
            f"{r['flop_per_byte']:.3g} | {r['tflops']:.3g} | {pct} | {roof} |"
        )
    return "\n".join(lines)


def section(args, config, rows, peak) -> str:
    import flax
    import optax

    dev = jax.devices()[0]
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    cmd = "python benchmarks/learner.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    sizes = (
        f"obs {args.obs_dim}, act {args.act_dim}, K {args.tasks}, B {config.batch_size} segments x "
        f"L {config.segment_length}, N {config.num_value_samples} samples for V', policy "
        f"{config.policy_torso}+{config.policy_head} per head, critic "
        f"{config.critic_torso}+{config.critic_head} per head, float32, matmul precision "
        f"{jax.config.jax_default_matmul_precision or 'default'}"
    )
    return (
        f"\n## Learner update time vs lanes: {dev.platform} {dev.device_kind} ({now})\n\n"
        f"- Device: {dev.platform}, `{dev.device_kind}`, {jax.device_count()} device(s); host "
        f"{platform.machine()} with {__import__('os').cpu_count()} CPU cores\n"
        f"- Versions: jax {jax.__version__}, flax {flax.__version__}, optax {optax.__version__}, "
        f"Python {platform.python_version()}\n"
        f"- Sizes: {sizes}\n"
        f"- Timing: median of {args.reps} runs of {args.updates} updates in one jitted fori_loop, "
        f"after a compile run\n"
        f"- Matmul rate measured in this run ([{args.matmul_n}]^2 float32, chained): "
        f"default {peak['default'] / 1e12:.3g} TFLOP/s, highest {peak['highest'] / 1e12:.3g} "
        f"TFLOP/s; memory rate (a streaming kernel, 8 in-place passes over {args.stream_mb} MiB): "
        f"{peak['memory'] / 1e9:.4g} GB/s, so the roofline's ridge is at "
        f"{peak['default'] / peak['memory']:.3g} FLOP/byte at the default precision\n"
        f"- Command: `{cmd}`\n\n{table(rows, peak)}\n"
    )


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--lanes", default="1,8,32,128", help="comma-separated lane counts E")
    p.add_argument("--obs-dim", type=int, default=244)
    p.add_argument("--act-dim", type=int, default=18)
    p.add_argument("--tasks", type=int, default=4)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--updates", type=int, default=10, help="updates per timed run")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--tiny", action="store_true", help="32-unit networks (smoke test)")
    p.add_argument("--matmul-n", type=int, default=4096, help="size of the reference matmuls")
    p.add_argument("--stream-mb", type=int, default=1024, help="MiB of the memory-rate kernel")
    p.add_argument("--cost-only", action="store_true", help="the counts only, nothing timed")
    p.add_argument(
        "--breakdown",
        action="store_true",
        help="one lane's matmul FLOPs by operand shapes (from the jaxpr), nothing timed",
    )
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    return p.parse_args(argv)


def main(argv=None) -> None:
    args = parse(argv)
    lanes = [int(x) for x in args.lanes.split(",") if x]
    config = agent.AgentConfig(batch_size=args.batch, replay_capacity=3200, scheduler="sac_u")
    if args.tiny:
        small = dict(policy_torso=(32, 32), policy_head=(32,), critic_torso=(32, 32))
        config = dataclasses.replace(config, critic_head=(32,), **small)
    env = synthetic_env(args.obs_dim, args.act_dim, args.tasks)
    if args.breakdown:
        print(breakdown_table(config, env))
        return
    if args.cost_only:
        print(cost_table([cost_lanes(config, env, e) for e in lanes]))
        return
    rows = []
    for e in lanes:
        rows.append(time_lanes(config, env, e, args.updates, args.reps))
        print(table(rows[-1:]).splitlines()[-1], flush=True)
    peak = {k: matmul_rate(args.matmul_n, k) for k in ("default", "highest")}
    peak["memory"] = memory_rate(args.stream_mb)
    text = section(args, config, rows, peak)
    print(text)
    if not args.no_write:
        if not RESULTS.exists():
            RESULTS.write_text(
                "# Benchmark results\n\nSections are appended by the scripts in "
                "`benchmarks/`; each names its device, versions and command.\n"
            )
        with RESULTS.open("a") as f:
            f.write(text)


if __name__ == "__main__":
    main()
