"""Benchmark: env steps/s of Brax's SAC vs ours (SAC-X `train_chunk`) on the same hebijax env.

Shape letters: E parallel envs (our lanes; Brax's `num_envs`), N control steps per episode, U our
learner updates per env step (`agent.learner_steps_per_env_step`), G Brax's
`grad_updates_per_step`.

For each creature and E, in one process on one device, both sides learn from scratch on the same
env (`experiments/single_task.py:<creature>,<task>`, or `experiments/tiny.py:<creature>,<task>,
fixed` with --tiny) at the same E:

- ours: `end_to_end.bench` (AOT compile, one warm-up chunk that fills the replay up to one
  episode per lane so that learning is on, then the median of --chunks timed chunks of one
  episode, block_until_ready). env steps/s = E * N / chunk seconds.
- Brax: `brax.training.agents.sac.train.train` on `HebiEnv`, a thin adapter that makes one
  un-batched hebijax env (`exp.env_fns`: the same reset/step, physics, actuator model, sensing and
  rewards as ours) a `brax.envs.base.Env`: the hebijax env state is the `pipeline_state`, reward =
  the first reward channel (the run's one task), done = 0 (episodes end only by truncation, as
  ours). Brax wraps it itself (`wrap_env=True`: vmap over E, episode truncation at
  `episode_length` = N, auto-reset to the first state). Its replay is prefilled with
  `min_replay_size` = E * (our min_replay_steps, one episode) transitions without learning, as our
  warm-up; then it runs --chunks + 1 training epochs of exactly N vectorised steps each
  (`num_timesteps` and `num_evals` are set so), each step one vectorised env step of E envs
  followed by G gradient updates. The first epoch includes the XLA compile of the epoch and is
  reported as warm-up only; Brax env steps/s is the median, over the later epochs, of Brax's own
  `training/sps` (handed to `progress_fn`): E * N / wall time of the epoch call, timed by Brax
  around the jitted epoch and a block_until_ready on its metrics, so it excludes compile,
  prefill and the evaluations between epochs. To keep those evaluations (which are not timed)
  cheap, Brax evaluates on a null env of the same sizes (`NullEnv`, 1 env).

Update ratio. Ours: every lane is an independent learner and does U updates per control step, so
one vectorised step of E lanes costs E * U learner updates of one batch each. Brax has one
learner for all E envs and does G updates per vectorised step. Default (--match env-step): G =
U * E, i.e. the same learner updates per env step (per transition collected: U on both sides,
the replay ratio), hence the same number of updates of the same batch size per vectorised step;
this is the comparison of the target. --match vector-step: G = U, i.e. Brax does U updates per
vectorised step = U / E per env step, E times less learner work than ours (shown for reference:
it is what Brax's defaults would do with one learner for all envs). --match both: both rows.

Batch and networks as close as Brax allows: Brax `batch_size` = our B segments x L steps (320
transitions; tiny 20); policy MLP = our policy torso + head sizes (256-256-100; tiny 16-16-8), Q
MLP = our critic torso + head (400-400-300; tiny 16-16-8), ELU, no LayerNorm (ours has one after
the first torso layer; Brax has it after every layer or none), one critic (`n_critics=1`: ours
has one; Brax's default is 2), lr and discount ours, Brax's replay capacity = E * ours per lane.
Not matched (Brax has no option for it): Brax's update is 1-step TD with one next-action sample,
a learned temperature and Polyak targets; ours is Retrace over L-step segments with 10 value
samples, fixed temperature and hard targets, i.e. ours does more compute per update. Brax's
auto-reset restores each env's first state (a select over the env state every step); ours resets
with fresh randomisation once per episode.

Brax 0.14 still calls `jax.device_put_replicated`, which JAX 0.10 dropped: the script then puts
its own replacement (`_replicate`) on the jax module before Brax runs. Brax pmaps over every local
device and ours shards lanes over them too: for one card, expose one (CUDA_VISIBLE_DEVICES).

Usage:
    python benchmarks/peer.py --creatures daisy4 --lanes 1,15,105              # GPU, paper sizes
    python benchmarks/peer.py --tiny --lanes 2 --creatures daisy4 --no-write   # CPU smoke
Needs `brax` (not in requirements/: a benchmark-only dependency). Appends a dated section to
benchmarks/RESULTS.md (card, versions, date, command) unless --no-write.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import time

import common
import end_to_end

MATCHES = {"env-step": ("env-step",), "vector-step": ("vector-step",)}
MATCHES["both"] = MATCHES["env-step"] + MATCHES["vector-step"]


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creatures", default="daisy4", help="comma-separated creatures")
    p.add_argument("--lanes", type=common.ints, default="1,15,105", help="batch sizes E")
    p.add_argument("--task", default="walk_forward", help="the single task of every env")
    p.add_argument("--chunks", type=int, default=2, help="timed episodes per side (after warm-up)")
    p.add_argument("--replay-episodes", type=int, default=100, help="replay capacity per env")
    p.add_argument(
        "--match", choices=sorted(MATCHES), default="env-step", help="update-ratio equivalence"
    )
    p.add_argument("--seed", type=int, default=0, help="Brax's seed")
    p.add_argument("--tiny", action="store_true", help="experiments/tiny.py sizes (CPU smoke)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    common.add_set_option(p)  # the env's config is ours on both sides, so are its overrides
    args = p.parse_args(argv)
    if args.chunks < 1:
        p.error("--chunks must be >= 1")
    return args


def _replicate(tree, devices):
    """Stack `tree` on a new leading axis, one slice per device (JAX >= 0.10 removed
    `jax.device_put_replicated`, which Brax's SAC still calls for its training state)."""
    import jax
    import jax.numpy as jnp
    import numpy as np

    mesh = jax.sharding.Mesh(np.asarray(devices), ("devices",))
    sharding = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("devices"))
    stack = lambda x: jnp.broadcast_to(jnp.asarray(x)[None], (len(devices), *jnp.shape(x)))
    return jax.device_put(jax.tree.map(stack, tree), sharding)


def _brax():
    """Brax's modules, imported quietly (mjx prints a warp notice)."""
    import jax

    if not hasattr(jax, "device_put_replicated"):
        jax.device_put_replicated = _replicate
    with contextlib.redirect_stdout(io.StringIO()):
        from brax.envs import base
        from brax.training import distribution, networks
        from brax.training.agents.sac import networks as sac_networks
        from brax.training.agents.sac import train as sac_train
    return base, distribution, networks, sac_networks, sac_train


def make_env_classes():
    """(HebiEnv, NullEnv): Brax `Env` subclasses, built lazily so --help works without brax."""
    import jax.numpy as jnp

    base = _brax()[0]

    class HebiEnv(base.Env):
        """One un-batched hebijax env (`EnvFns`) behind Brax's Env interface."""

        def __init__(self, env_fns):
            self._fns = env_fns

        def reset(self, rng):
            env_state, obs = self._fns.reset(rng)
            zero = jnp.zeros((), jnp.float32)
            return base.State(pipeline_state=env_state, obs=obs, reward=zero, done=zero)

        def step(self, state, action):
            env_state, obs, rewards, _ = self._fns.step(state.pipeline_state, action)
            reward = rewards[0].astype(jnp.float32)
            return state.replace(
                pipeline_state=env_state, obs=obs, reward=reward, done=jnp.zeros_like(reward)
            )

        @property
        def observation_size(self) -> int:
            return self._fns.obs_dim

        @property
        def action_size(self) -> int:
            return self._fns.act_dim

        @property
        def backend(self) -> str:
            return "mjx"

    class NullEnv(base.Env):
        """Same sizes, no dynamics: Brax's (untimed) evaluations cost next to nothing."""

        def __init__(self, obs_dim: int, act_dim: int):
            self._obs_dim, self._act_dim = obs_dim, act_dim

        def reset(self, rng):
            zero = jnp.zeros((), jnp.float32)
            obs = jnp.zeros((self._obs_dim,), jnp.float32)
            return base.State(pipeline_state=zero, obs=obs, reward=zero, done=zero)

        def step(self, state, action):
            return state.replace(reward=jnp.mean(action) * 0.0)

        @property
        def observation_size(self) -> int:
            return self._obs_dim

        @property
        def action_size(self) -> int:
            return self._act_dim

        @property
        def backend(self) -> str:
            return "none"

    return HebiEnv, NullEnv


def network_factory(agent_config):
    """Brax SAC networks with our policy and critic layer sizes (see the module docstring)."""
    import jax

    _, distribution, networks, sac_networks, _ = _brax()
    policy_sizes = tuple(agent_config.policy_torso) + tuple(agent_config.policy_head)
    critic_sizes = tuple(agent_config.critic_torso) + tuple(agent_config.critic_head)

    def make(observation_size, action_size, preprocess_observations_fn):
        dist = distribution.NormalTanhDistribution(event_size=action_size)
        policy = networks.make_policy_network(
            dist.param_size,
            observation_size,
            preprocess_observations_fn=preprocess_observations_fn,
            hidden_layer_sizes=policy_sizes,
            activation=jax.nn.elu,
        )
        q = networks.make_q_network(
            observation_size,
            action_size,
            preprocess_observations_fn=preprocess_observations_fn,
            hidden_layer_sizes=critic_sizes,
            activation=jax.nn.elu,
            n_critics=1,
        )
        return sac_networks.SACNetworks(
            policy_network=policy, q_network=q, parametric_action_distribution=dist
        )

    return make, policy_sizes, critic_sizes


def grad_updates(match: str, u: float, lanes: int) -> int | None:
    """Brax's G for our U and E under `match`, or None where G would not be a whole number."""
    g = u * lanes if match == "env-step" else u
    return int(round(g)) if g >= 1 and abs(g - round(g)) < 1e-9 else None


def bench_brax(creature: str, lanes: int, match: str, args) -> dict:
    exp = end_to_end.experiment(creature, lanes, args)
    fns, c = exp.env_fns, exp.agent_config
    n = fns.episode_steps
    g = grad_updates(match, c.learner_steps_per_env_step, lanes)
    out = {"creature": creature, "E": lanes, "N": n, "match": match, "G": g}
    if g is None:
        return out | {"skip": f"U={c.learner_steps_per_env_step} x E not a whole G"}
    hebi_env, null_env = make_env_classes()
    make_nets, policy_sizes, critic_sizes = network_factory(c)
    sac_train = _brax()[4]
    min_steps = n if c.min_replay_steps is None else c.min_replay_steps
    prefill = lanes * min_steps  # transitions; Brax prefills ceil(prefill / E) vectorised steps
    epochs = args.chunks + 1  # the first is the warm-up (compile)
    num_timesteps = prefill + epochs * n * lanes  # -> exactly N vectorised steps per epoch
    capacity = min(c.replay_capacity, c.total_env_steps or c.replay_capacity)
    capacity = max(capacity * lanes, num_timesteps)
    epoch_metrics = []

    def progress(step, metrics):
        if "training/sps" in metrics:
            epoch_metrics.append((int(step), float(metrics["training/sps"])))

    start = time.perf_counter()
    sac_train.train(
        environment=hebi_env(fns),
        num_timesteps=num_timesteps,
        episode_length=n,
        wrap_env=True,
        num_envs=lanes,
        num_eval_envs=1,
        eval_env=null_env(fns.obs_dim, fns.act_dim),
        learning_rate=c.learning_rate,
        discounting=c.discount,
        seed=args.seed,
        batch_size=c.batch_size * c.segment_length,
        num_evals=epochs + 1,  # initial eval + one per epoch
        min_replay_size=prefill,
        max_replay_size=capacity,
        grad_updates_per_step=g,
        network_factory=make_nets,
        progress_fn=progress,
    )
    total_s = time.perf_counter() - start
    if len(epoch_metrics) != epochs:
        raise RuntimeError(f"Brax ran {len(epoch_metrics)} training epochs, expected {epochs}")
    ends = [step for step, _ in epoch_metrics]
    steps = [b - a for a, b in zip([prefill, *ends[:-1]], ends, strict=True)]
    if any(s != n * lanes for s in steps):
        raise RuntimeError(f"Brax epochs of {steps} env steps, expected {n * lanes} each")
    sps = statistics.median(s for _, s in epoch_metrics[1:])
    return out | {
        "steps_per_s": sps,
        "updates_per_env_step": g / lanes,
        "batch": c.batch_size * c.segment_length,
        "warmup_s": n * lanes / epoch_metrics[0][1],
        "epoch_s": n * lanes / sps,
        "total_s": total_s,
        "policy": "-".join(map(str, policy_sizes)),
        "critic": "-".join(map(str, critic_sizes)),
    }


def bench_ours(creature: str, lanes: int, args) -> dict:
    r = end_to_end.bench(creature, lanes, args)
    c = end_to_end.experiment(creature, lanes, args).agent_config
    return r | {
        "steps_per_s": lanes * r["N"] / r["chunk_s"],
        "updates_per_env_step": r["updates_per_chunk"] / r["N"],
        "batch": c.batch_size * c.segment_length,
        "U": c.learner_steps_per_env_step,
    }


HEADERS = [
    "creature",
    "E",
    "N steps/episode",
    "update match",
    "Brax G",
    "updates / env step (ours, Brax)",
    "updates / vectorised step (ours E·U, Brax G)",
    "batch transitions (ours, Brax)",
    "ours env steps/s",
    "Brax env steps/s",
    "ours / Brax",
    "ours compile s",
    "ours chunk s",
    "Brax warm-up epoch s (incl. compile)",
    "Brax epoch s",
]


def row(ours: dict, brax: dict) -> list:
    head = [ours["creature"], ours["E"], ours["N"], brax["match"], brax["G"] or "n/a"]
    if "skip" in brax:
        return head + ["n/a"] * (len(HEADERS) - len(head) - 1) + [brax["skip"]]
    return head + [
        f"{ours['updates_per_env_step']:.3g}, {brax['updates_per_env_step']:.3g}",
        f"{ours['E'] * ours['updates_per_env_step']:.3g}, {brax['G']}",
        f"{ours['batch']}, {brax['batch']}",
        ours["steps_per_s"],
        brax["steps_per_s"],
        f"{ours['steps_per_s'] / brax['steps_per_s']:.2f}x",
        ours["lower_s"] + ours["compile_s"],
        ours["chunk_s"],
        brax["warmup_s"],
        brax["epoch_s"],
    ]


def main(argv=None) -> None:
    args = parse(argv)
    with contextlib.redirect_stdout(io.StringIO()):  # mjx prints a "Failed to import warp" notice
        import hebijax.creatures  # noqa: F401
    _brax()  # fail early if brax is missing
    rows, nets = [], ""
    for creature in [c.strip() for c in args.creatures.split(",") if c.strip()]:
        for lanes in args.lanes:
            ours = bench_ours(creature, lanes, args)
            for match in MATCHES[args.match]:
                brax = bench_brax(creature, lanes, match, args)
                nets = nets or (
                    f"policy {brax['policy']}, critic {brax['critic']}" if "policy" in brax else ""
                )
                rows.append(row(ours, brax))
                print(common.markdown_table(HEADERS, [rows[-1]]).splitlines()[-1], flush=True)
    import importlib.metadata as md

    sizes = "tiny (experiments/tiny.py)" if args.tiny else "paper (experiments/single_task.py)"
    body = (
        f"Sizes: {sizes}, task {args.task}, replay {args.replay_episodes} episodes per env; "
        f"brax {md.version('brax')}; Brax networks {nets or 'n/a'} (ELU, 1 critic). Same env "
        "(hebijax `EnvFns` behind a Brax `Env` adapter), same E, same device, same process. "
        "Ours: median of "
        f"{args.chunks} timed chunks (one episode each) after an AOT compile and one warm-up "
        f"chunk. Brax: median `training/sps` of {args.chunks} timed epochs (N vectorised steps "
        "each) after a prefill of one episode per env and one warm-up epoch (compile). Update "
        "match env-step: Brax G = U·E updates per vectorised step, i.e. both do U updates per "
        "env step; vector-step: G = U (Brax does E times fewer updates than ours). Target: "
        "ours >= 2x Brax at env-step match.\n\n" + common.markdown_table(HEADERS, rows)
    )
    common.emit("Peer: Brax SAC vs ours, env steps/s on the same env", body, args.no_write)


if __name__ == "__main__":
    main()
