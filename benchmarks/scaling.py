"""Benchmark: aggregate robot-seconds per wall-second on 1, 2, 4, 8 devices at fixed lanes/device.

Shape letters: D devices, E = D x lanes-per-device lanes, N control steps per chunk.

For each D: a "lanes" mesh over the first D devices (`hebijax.sharding.make_mesh(D)`), E lanes
initialised on their devices (`init_sharded`) and advanced by the sharded chunk
(`make_sharded_chunk`: shard_map of the vmapped chunk, no communication). The chunk is
AOT-compiled, one warm-up chunk turns learning on, then --chunks chunks are timed. Reported:
aggregate robot-s per wall-s, per device, and the scaling efficiency (rate_D / (D x rate_1)).

Environments: `--env hebijax` (default) uses `experiments/single_task.py:<creature>,walk_forward`
at the paper's sizes, or `experiments/tiny.py` with --tiny; `--env toy` uses the learner's toy MJX
pendulum with tiny networks (cheapest compile; for a CPU check of the plumbing).

On a CPU host, `--cpu-devices N` splits the CPU into N JAX devices (XLA flag
--xla_force_host_platform_device_count, set before JAX starts). Those devices share the same
cores, so CPU numbers test the code path, NOT GPU scaling.

Usage:
    python benchmarks/scaling.py --devices 1,2,4,8 --lanes-per-device 15          # GPUs
    python benchmarks/scaling.py --cpu-devices 4 --devices 1,2,4 --env toy \\
        --lanes-per-device 2 --chunks 2                                          # CPU smoke
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time

import common

TOY_CONTROL_DT_S = 0.05  # toy pendulum: 5 substeps x 0.01 s (hebijax.sacx.toy_env)


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--devices", type=common.ints, default="1,2,4,8", help="device counts D")
    p.add_argument("--lanes-per-device", type=int, default=15, help="lanes per device")
    p.add_argument("--env", choices=("hebijax", "toy"), default="hebijax")
    p.add_argument("--creature", default="daisy4", help="creature of --env hebijax")
    p.add_argument("--task", default="walk_forward", help="task of --env hebijax")
    p.add_argument("--tiny", action="store_true", help="experiments/tiny.py sizes")
    p.add_argument("--replay-episodes", type=int, default=100, help="replay capacity per lane")
    p.add_argument("--chunks", type=int, default=2, help="timed chunks (after one warm-up)")
    p.add_argument("--cpu-devices", type=int, default=0, help="split the CPU into N devices")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    return p.parse_args(argv)


def learner_and_env(lanes: int, args):
    """(agent config, EnvFns, chunk steps N, control dt s, seed) for E lanes."""
    if args.env == "toy":
        from hebijax.sacx import agent
        from hebijax.sacx.toy_env import make_pendulum

        cfg = agent.AgentConfig(
            policy_torso=(16, 16),
            policy_head=(8,),
            critic_torso=(16, 16),
            critic_head=(8,),
            batch_size=4,
            num_value_samples=2,
            segment_length=5,
            replay_capacity=2000,
            scheduler="sac_u",
        )
        return cfg, make_pendulum(episode_steps=20, sequence_steps=10), 20, TOY_CONTROL_DT_S, 0
    spec = "tiny.py" if args.tiny else "single_task.py"
    arg = f"{args.creature},{args.task}" + (",fixed" if args.tiny else "")
    overrides = {"num_seeds": lanes, "budget_episodes": args.replay_episodes}
    exp = common.build_experiment(f"experiments/{spec}:{arg}", overrides)
    return exp.agent_config, exp.env_fns, exp.chunk_steps, exp.env_config.control_dt, exp.seed


def bench(devices: int, args) -> dict:
    import jax

    from hebijax import sharding

    lanes = devices * args.lanes_per_device
    cfg, env, steps, dt, seed = learner_and_env(lanes, args)
    mesh = sharding.make_mesh(devices)
    keys = jax.random.split(jax.random.key(seed), lanes)  # [E], as Experiment.init_state
    state = jax.block_until_ready(sharding.init_sharded(cfg, env, keys, mesh))
    chunk = sharding.make_sharded_chunk(cfg, env, steps, mesh, name=f"scaling_{devices}")
    key = lambda i: jax.random.fold_in(jax.random.key(seed + 1), i)  # noqa: E731
    compiled, lower_s, compile_s = common.aot_compile(chunk.jitted, state, key(0))
    state, m = jax.block_until_ready(compiled(state, key(0)))  # warm-up: learning starts
    times = []
    for i in range(1, args.chunks + 1):
        start = time.perf_counter()
        state, m = jax.block_until_ready(compiled(state, key(i)))
        times.append(time.perf_counter() - start)
    run_s = sorted(times)[len(times) // 2]
    rate = lanes * steps * dt / run_s
    return {
        "D": devices,
        "E": lanes,
        "N": steps,
        "rate": rate,
        "per_device": rate / devices,
        "updates": int(m["learner"]["updates"][0]),
        "lower_s": lower_s,
        "compile_s": compile_s,
        "chunk_s": run_s,
    }


HEADERS = [
    "D devices",
    "E lanes",
    "N steps/chunk",
    "robot-s / wall-s",
    "per device",
    "efficiency vs D=1",
    "learner updates / chunk",
    "trace+lower s",
    "XLA compile s",
    "chunk s (median)",
]


def rows(results: list[dict]) -> list[list]:
    base = next((r["per_device"] for r in results if r["D"] == 1), None)
    out = []
    for r in results:
        eff = "n/a (no D=1 row)" if base is None else r["per_device"] / base
        out.append(
            [r["D"], r["E"], r["N"], r["rate"], r["per_device"], eff, r["updates"]]
            + [r["lower_s"], r["compile_s"], r["chunk_s"]]
        )
    return out


def main(argv=None) -> None:
    args = parse(argv)
    if args.cpu_devices:
        common.force_cpu_devices(args.cpu_devices)
    import jax

    with contextlib.redirect_stdout(io.StringIO()):  # mjx prints a "Failed to import warp" notice
        import hebijax.creatures  # noqa: F401
    available = jax.device_count()
    wanted = [d for d in args.devices if d <= available]
    skipped = [d for d in args.devices if d > available]
    results = []
    for d in wanted:
        results.append(bench(d, args))
        print(common.markdown_table(HEADERS, rows(results)[-1:]).splitlines()[-1], flush=True)
    what = "toy pendulum" if args.env == "toy" else f"{args.creature} {args.task}"
    sizes = "tiny" if args.env == "toy" or args.tiny else "paper"
    note = (
        f"Env {what} ({sizes} sizes), {args.lanes_per_device} lanes per device, "
        + ("" if args.env == "toy" else f"replay {args.replay_episodes} episodes per lane, ")
        + f"median of {args.chunks} timed chunks after an AOT compile and one warm-up chunk."
    )
    if args.cpu_devices:
        note += (
            f" CPU split into {args.cpu_devices} forced host devices sharing the same cores: "
            "this exercises the sharded code path and does NOT measure GPU scaling."
        )
    if skipped:
        note += f" Skipped D={skipped}: only {available} devices."
    body = note + "\n\n" + common.markdown_table(HEADERS, rows(results))
    common.emit("Scaling over devices (lanes sharded)", body, args.no_write)


if __name__ == "__main__":
    main()
