"""Shared experiment defaults: the one set of hyper-parameters every experiment composes.

``base_config()`` returns a ConfigDict whose ``agent`` and ``env`` sections are generated from the
frozen dataclasses ``hebijax.sacx.agent.AgentConfig`` and ``hebijax.env.EnvConfig`` (their defaults
are the paper's / SACX.md's values), so no default is written twice. Experiment files in
``experiments/`` only compose: they pick creature, tasks, scheduler and budget. ``validate(cfg)``
turns a config into checked objects or raises ``ConfigError`` naming the field.
"""

from __future__ import annotations

import dataclasses
import types
import typing

import ml_collections
from ml_collections import config_dict

from hebijax.config import ConfigError

FAMILIES = (
    "single_task",
    "multi_task",
    "reach_target",
    "rough_terrain",
    "skates",
    "real_robot",
    "quickstart",
    "tiny",
)
TERRAINS = ("flat", "pedestals")
# The agent fields where every experiment differs from AgentConfig's defaults (base_config).
SHIPPED_LEARNER = {
    "policy_kl_mean_weight": 1.0,
    "policy_kl_std_weight": 1.0,
    "policy_kl_mean_epsilon": 1.0,
    "policy_kl_std_epsilon": 0.5,
    "learner_steps_per_env_step": 4.0,
}
# The same fields at AgentConfig's defaults (the seed's plain SVG(0) at U = 1, tested equal),
# and as the items of a config.arms arm: "--config.arms=seed:" + SEED_LEARNER_ARM + ";shipped"
# runs the old learner beside the shipped one on paired seeds.
SEED_LEARNER = {
    "policy_kl_mean_weight": 0.0,
    "policy_kl_std_weight": 0.0,
    "policy_kl_mean_epsilon": None,
    "policy_kl_std_epsilon": None,
    "learner_steps_per_env_step": 1.0,
}
SEED_LEARNER_ARM = ",".join(f"{k}={v}" for k, v in SEED_LEARNER.items())
# AgentConfig fields that are derived from the run (not user settings).
_AGENT_DERIVED = ("total_env_steps", "obs_offset", "obs_scale")


def _field_default(field: dataclasses.Field):
    """A ConfigDict value for a dataclass field: its default (a nested dataclass becomes a
    section), or a typed placeholder for None."""
    default = field.default
    if dataclasses.is_dataclass(default):
        return section_from_dataclass(type(default))
    if default is not None:
        return default
    hint = field.type
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if isinstance(hint, types.UnionType | typing._UnionGenericAlias) and len(args) == 1:
        return config_dict.placeholder(args[0])
    return None


def section_from_dataclass(cls, exclude=()) -> ml_collections.ConfigDict:
    fields = [f for f in dataclasses.fields(cls) if f.name not in exclude]
    return ml_collections.ConfigDict({f.name: _field_default(f) for f in fields})


def base_config() -> ml_collections.ConfigDict:
    """The defaults; see the module docstring. Budgets are in episodes (800 steps = 20 s)."""
    from hebijax.env import EnvConfig
    from hebijax.sacx.agent import AgentConfig

    c = ml_collections.ConfigDict()
    c.family = "single_task"  # which paper table the run belongs to (report grouping)
    c.variant = ""  # e.g. "sac_q" / "baseline" (reach_target), "single" / "multi" (skates)
    c.creature = "daisy4"
    c.terrain = "flat"  # "flat" | "pedestals"
    # What-if action ranges, not the shipped design: "KIND=RAD,KIND=STRAIGHTEN:FOLD" sets every
    # joint of that kind (the joint name's last '_' part) to [-RAD, RAD] about its default pose,
    # or RAD toward straight and RAD toward folded (creatures.with_action_range), e.g.
    # "base=0.6". "" keeps the creature's own ranges (creatures/zoo.py, [E] estimates).
    c.action_ranges = ""
    c.tasks = "stand_upright"  # comma-separated task names; SAC-Q's main task is the last
    c.h_lift = 0.05  # m: r_lift = min(1, h / h_lift); 1.0 is the paper's literal min(1, h)
    c.seed = 0
    c.num_seeds = 3  # independent lanes, vmapped side by side
    # True: every task of `tasks` is its own single-task cell of num_seeds lanes (fixed
    # scheduler, one intention per lane), all cells side by side in one program.
    c.task_per_lane = False
    c.budget_episodes = 60
    # >= 0: end the run this many episodes after every lane has met all its tasks' thresholds
    # (hebijax.evaluate with config.eval; the episodes-to-threshold of a Table 1 cell is known
    # then) instead of at the budget; -1: run to the budget. A resume may change it.
    c.stop_after_met = -1
    c.chunk_episodes = 1  # episodes per jitted chunk (host work happens between chunks)
    c.realtime = False  # sleep the host loop to 25 ms per control step (demos, hardware)
    c.eval = ml_collections.ConfigDict({"window": 10, "success_rate": 0.5})
    c.log = ml_collections.ConfigDict(
        {
            "checkpoint_every_chunks": 1,
            # > 0 (one process): of those chunks, save only where this many seconds have passed
            # since the last save (the last chunk, a stop and keep_period_chunks' multiples always
            # save). A GPU program's save (~1 s) is 12-16 % of its 7 s episodes; a crash then
            # loses at most this much of training, which the resume re-runs exactly.
            "checkpoint_min_interval_s": 0.0,
            "keep_checkpoints": 3,
            # > 0: also keep every checkpoint whose chunk is a multiple of this (past policies
            # for benchmarks/policy_probe.py --chunk; on one process each adds its orbax items,
            # its replay entries being those of the latest checkpoint's chain until a new base)
            "keep_period_chunks": 0,
            # how the orbax items' arrays are written: "zstd" (orbax's default) or "none"
            # (faster saves where the replay is an orbax item, i.e. several processes;
            # benchmarks/NOTES.md)
            "checkpoint_compression": "zstd",
            "tensorboard": True,
        }
    )
    c.env = section_from_dataclass(EnvConfig)
    # Speed variants of the physics, not the shipped model: "field=value,..." of MjModel.opt
    # (e.g. "ls_iterations=4"). env.n_substeps != 10 also changes the physics step to
    # env.control_dt / env.n_substeps (e.g. 5 substeps = 5 ms). benchmarks/NOTES.md.
    c.physics_opt = ""
    # The MJX implementation that steps the physics: "jax" (MJX's own; every platform), "warp"
    # (MuJoCo Warp through MJX: needs the warp-lang package; its kernels are written for NVIDIA
    # GPUs; flat terrain only) or "auto", the default: "warp" on an NVIDIA GPU with warp-lang
    # installed and the flat terrain, else "jax" (`creatures.resolve_physics_impl`; results.json
    # records the one that ran). Same model and env, physics equal to 1e-5 in lane means;
    # benchmarks/NOTES.md and RESULTS.md compare them.
    c.physics_impl = "auto"
    # Speed variants of MuJoCo Warp's own options, "field=int,..." (creatures.WARP_OPT_FIELDS,
    # e.g. "graph_conditional=0"), when the physics is Warp; "" keeps MJX's defaults.
    c.physics_warp_opt = ""
    # Hyper-parameter arms side by side in one program, each with all the run's lanes (same
    # seeds, so arm lanes are paired): "name:field=value,...;name2:..." over the per-lane agent
    # fields (agent.PER_LANE_FIELDS: the trust region, the saturation guard, the smoothness
    # weight, U = learner_steps_per_env_step), e.g.
    # "base;tr:policy_kl_mean_weight=1,..." or "base;guard:policy_preact_weight=1".
    # "" is one arm, the agent section as it is. Table 1 cells stay one set of hyper-parameters
    # per arm; results.json has an aggregate per arm.
    c.arms = ""
    c.agent = section_from_dataclass(AgentConfig, exclude=_AGENT_DERIVED)
    c.agent.scheduler = "fixed"
    # The shipped learner (session 35; docs/results/README.md, "tr_u4"): AgentConfig's own
    # defaults are the seed's plain SVG(0) at U = 1 (SACX.md); every experiment runs Finding 6's
    # adapted trust region about the target policy with U = 4 learner updates per env step. It
    # met session 32's pre-written decision rule on paired GPU seeds (Daisy6, Daisy4, Dog stand;
    # Daisy4, Dog lift) and on the CPU Daisy3 stand. An arm "seed:" + SEED_LEARNER_ARM runs the
    # old one beside it.
    c.agent.update(SHIPPED_LEARNER)
    return c


def task_names(cfg) -> tuple[str, ...]:
    return tuple(t.strip() for t in cfg.tasks.split(",") if t.strip())


def flat(tree: dict, prefix: str = "") -> dict:
    """A nested dict as {"dotted.field": leaf value}, e.g. {"agent.obs_16bit": False}."""
    out = {}
    for k, v in tree.items():
        out |= flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v}
    return out


def with_defaults(saved: dict, defaults: dict) -> dict:
    """`saved` with every key it lacks taken from `defaults`, recursively (saved values win)."""
    merged = dict(saved)
    for key, value in defaults.items():
        if key not in merged:
            merged[key] = value
        elif isinstance(value, dict) and isinstance(merged[key], dict):
            merged[key] = with_defaults(merged[key], value)
    return merged


def saved_config(saved: dict) -> ml_collections.ConfigDict:
    """A run's config.json as a ConfigDict, with the fields added to hebijax since it was
    written set to their defaults (so `validate` and `build` read an old run)."""
    return ml_collections.ConfigDict(with_defaults(saved, base_config().to_dict()))


def _int_at_least(cfg, path: str, low: int = 1) -> None:
    """ConfigError unless config.<path> (dotted, e.g. "log.keep_checkpoints") is an int >= low."""
    value = cfg
    for part in path.split("."):
        value = value[part]
    if not isinstance(value, int) or isinstance(value, bool) or value < low:
        raise ConfigError(f"config.{path}={value!r}: must be an integer >= {low}")


def _dataclass_from_section(cls, section, prefix: str, **extra):
    """Build and validate a frozen dataclass (nested sections become nested dataclasses); its
    ValueErrors become ConfigErrors on `prefix`."""
    values = dict(section.to_dict()) | extra
    for f in dataclasses.fields(cls):
        value = values.get(f.name)
        if isinstance(value, list):
            values[f.name] = tuple(value)
        elif isinstance(value, dict) and dataclasses.is_dataclass(f.default):
            values[f.name] = _dataclass_from_section(
                type(f.default), section[f.name], f"{prefix}.{f.name}"
            )
    try:
        obj = cls(**values)
        return obj.validate() if hasattr(obj, "validate") else obj
    except (ValueError, TypeError) as err:
        message = str(err).replace(f"{cls.__name__}.", f"config.{prefix}.")
        raise ConfigError(message.splitlines()[0]) from None


def parse_physics_opt(text: str) -> dict[str, float]:
    """config.physics_opt "a=1,b=2" -> {"a": 1.0, "b": 2.0}; ConfigError names a bad item."""
    import mujoco

    default = mujoco.MjOption()
    allowed = [n for n in dir(default) if not n.startswith("_") and n != "timestep"]
    allowed = sorted(n for n in allowed if isinstance(getattr(default, n), int | float))
    why = "is not a scalar MjModel.opt field"
    tail = " (the step is config.env.n_substeps)"
    return _field_values("physics_opt", text, allowed, why, tail, float, "NUMBER")


def parse_warp_opt(text: str) -> dict[str, int]:
    """config.physics_warp_opt "a=1,b=0" -> {"a": 1, "b": 0}; ConfigError names a bad item."""
    from hebijax import creatures

    allowed = list(creatures.WARP_OPT_FIELDS)
    opt = _field_values("physics_warp_opt", text, allowed, "is not a Warp option", "", int, "INT")
    try:
        creatures.check_warp_opt_values(opt)
    except ValueError as err:
        raise ConfigError(f"config.physics_warp_opt={text!r}: {err}") from None
    return opt


def _field_values(name: str, text: str, allowed: list, why: str, tail: str, convert, form: str):
    """config.<name> "a=1,b=2" -> {"a": convert("1"), ...}; ConfigError names a field outside
    `allowed` ("<field> <why>; allowed [...]<tail>") or an item not of the form FIELD=<form>."""
    values = {}
    for item in (i.strip() for i in str(text).split(",") if i.strip()):
        field, sep, value = item.partition("=")
        field = field.strip()
        if field not in allowed:
            raise ConfigError(f"config.{name}={text!r}: {field!r} {why}; allowed {allowed}{tail}")
        try:
            values[field] = convert(value.strip())
        except ValueError:
            sep = ""
        if not sep:
            raise ConfigError(f"config.{name}={text!r}: expected FIELD={form}, got {item!r}")
    return values


def split_arms(text: str) -> list[tuple[str, str]]:
    """config.arms "base;tr:f=v,..." -> [("base", ""), ("tr", "f=v,...")], names stripped."""
    parts = (p.strip().partition(":") for p in str(text or "").split(";") if p.strip())
    return [(name.strip(), items) for name, _, items in parts]


def arm_value(value: str) -> float | None:
    """One config.arms item's value: "None" or a number (ValueError otherwise)."""
    return None if value == "None" else float(value)


def parse_arms(text: str, agent_cfg) -> tuple[tuple[str, typing.Any], ...]:
    """config.arms "base;tr:f=v,..." -> ((name, AgentConfig), ...) with each arm's fields
    replaced in `agent_cfg` and validated; () for "". ConfigError names the bad part."""
    from hebijax.sacx.agent import PER_LANE_FIELDS

    arms = []
    for name, items in split_arms(text):
        if not name.replace("_", "").replace("-", "").isalnum():
            raise ConfigError(
                f"config.arms={text!r}: arm name {name!r} must be letters, digits, '_' or '-'"
            )
        if name in (n for n, _ in arms):
            raise ConfigError(f"config.arms={text!r}: arm {name!r} appears twice")
        values = {}
        for item in (i.strip() for i in items.split(",") if i.strip()):
            field, sep, value = (x.strip() for x in item.partition("="))
            if field not in PER_LANE_FIELDS:
                raise ConfigError(
                    f"config.arms={text!r}: arm {name!r} sets {field!r}; arms may set only "
                    f"the per-lane agent fields {list(PER_LANE_FIELDS)}"
                )
            try:
                values[field] = arm_value(value)
            except ValueError:
                sep = ""
            if not sep:
                raise ConfigError(
                    f"config.arms={text!r}: arm {name!r}: expected FIELD=NUMBER or "
                    f"FIELD=None, got {item!r}"
                )
        try:
            arms.append((name, dataclasses.replace(agent_cfg, **values).validate()))
        except ValueError as err:
            message = str(err).replace("AgentConfig.", f"config.arms[{name}].")
            raise ConfigError(message.splitlines()[0]) from None
    return tuple(arms)


def _with_action_ranges(creature, text: str):
    """The creature with config.action_ranges applied ("" -> unchanged); ConfigError names the
    field, the bad item, and the creature's joint kinds."""
    from hebijax import creatures

    try:
        ranges = creatures.parse_action_ranges(text, "config.action_ranges")
    except ValueError as err:
        raise ConfigError(str(err)) from None
    if not ranges:
        return creature
    try:
        return creatures.with_action_range(creature, ranges)
    except ValueError as err:
        raise ConfigError(f"config.action_ranges={text!r}: {err}") from None


def validate(cfg) -> dict:
    """Check every field; returns the built pieces: creature, tasks, env and agent configs."""
    from hebijax import checkpoint, creatures, tasks
    from hebijax.env import EnvConfig
    from hebijax.sacx.agent import AgentConfig

    if cfg.family not in FAMILIES:
        raise ConfigError(f"config.family={cfg.family!r}: allowed {FAMILIES}")
    if cfg.creature not in creatures.names():
        raise ConfigError(f"config.creature={cfg.creature!r}: known creatures {creatures.names()}")
    if cfg.terrain not in TERRAINS:
        raise ConfigError(f"config.terrain={cfg.terrain!r}: allowed {TERRAINS}")
    for name in ("num_seeds", "budget_episodes", "chunk_episodes"):
        _int_at_least(cfg, name)
    _int_at_least(cfg, "stop_after_met", -1)
    if cfg.seed < 0:
        raise ConfigError(f"config.seed={cfg.seed!r}: must be >= 0")
    if not 0 < cfg.h_lift <= 1.0:
        raise ConfigError(f"config.h_lift={cfg.h_lift!r}: must be in (0, 1] m")
    if not isinstance(cfg.eval.window, int) or cfg.eval.window < 1:
        raise ConfigError(f"config.eval.window={cfg.eval.window!r}: must be an integer >= 1")
    if not 0 < cfg.eval.success_rate <= 1:
        raise ConfigError(f"config.eval.success_rate={cfg.eval.success_rate!r}: must be in (0, 1]")
    for name in ("log.checkpoint_every_chunks", "log.keep_checkpoints"):
        _int_at_least(cfg, name)
    _int_at_least(cfg, "log.keep_period_chunks", 0)
    interval = cfg.log.get("checkpoint_min_interval_s", 0.0)
    if isinstance(interval, bool) or not isinstance(interval, int | float) or not interval >= 0:
        raise ConfigError(
            f"config.log.checkpoint_min_interval_s={interval!r}: must be a number of seconds >= 0"
        )
    if cfg.log.checkpoint_compression not in checkpoint.COMPRESSIONS:
        raise ConfigError(
            f"config.log.checkpoint_compression={cfg.log.checkpoint_compression!r}: "
            f"allowed {checkpoint.COMPRESSIONS}"
        )
    creature = creatures.load(cfg.creature, terrain=cfg.terrain)
    creature = _with_action_ranges(creature, cfg.action_ranges)
    impl = cfg.get("physics_impl", "jax")
    if impl not in creatures.PHYSICS_IMPL_CHOICES:
        raise ConfigError(f"config.physics_impl={impl!r}: allowed {creatures.PHYSICS_IMPL_CHOICES}")
    if impl == "warp" and cfg.terrain != "flat":
        raise ConfigError(
            f"config.physics_impl='warp' with config.terrain={cfg.terrain!r}: Warp "
            f"{creatures.WARP_TERRAIN_LIMIT}"
        )
    if impl == "warp" and not creatures.warp_installed():
        raise ConfigError(
            f"config.physics_impl='warp' needs NVIDIA Warp: {creatures.WARP_INSTALL_HINT}"
        )
    warp_opt = parse_warp_opt(cfg.get("physics_warp_opt", ""))
    runs = creatures.resolve_physics_impl(impl, cfg.terrain)
    if warp_opt and runs != "warp":
        raise ConfigError(
            f"config.physics_warp_opt={cfg.physics_warp_opt!r}: needs Warp physics, but "
            f"config.physics_impl={impl!r} runs {runs!r} here"
        )
    env_cfg = _dataclass_from_section(EnvConfig, cfg.env, "env")
    creature = creatures.with_physics(
        creature,
        timestep=env_cfg.control_dt / env_cfg.n_substeps,
        opt=parse_physics_opt(cfg.physics_opt),
    )
    names = task_names(cfg)
    try:
        tasks.validate_tasks(names, creature.spec.n_feet, cfg.creature)
    except ValueError as err:
        raise ConfigError(f"config.tasks={cfg.tasks!r}: {err}") from None
    if not isinstance(cfg.task_per_lane, bool):
        raise ConfigError(f"config.task_per_lane={cfg.task_per_lane!r}: allowed True or False")
    if cfg.task_per_lane and cfg.agent.scheduler != "fixed":
        raise ConfigError(
            f"config.agent.scheduler={cfg.agent.scheduler!r}: config.task_per_lane=True runs one "
            "single-task cell per task and needs 'fixed'"
        )
    if cfg.task_per_lane and cfg.agent.fixed_task != 0:
        raise ConfigError(
            f"config.agent.fixed_task={cfg.agent.fixed_task!r}: must be 0 with "
            "config.task_per_lane=True (each lane has one intention)"
        )
    if cfg.agent.scheduler == "fixed" and len(names) != 1 and not cfg.task_per_lane:
        raise ConfigError(
            f"config.agent.scheduler='fixed' runs one task but config.tasks has {len(names)}: "
            "use 'sac_u' or 'sac_q' for several, or config.task_per_lane=True for one cell each"
        )
    total_steps = cfg.budget_episodes * env_cfg.episode_steps
    agent_cfg = _dataclass_from_section(
        AgentConfig, cfg.agent, "agent", total_env_steps=total_steps
    )
    arms = parse_arms(cfg.get("arms", ""), agent_cfg)
    built = {"creature": creature, "tasks": names, "env": env_cfg, "agent": agent_cfg}
    return built | {"arms": arms, "warp_opt": warp_opt}
