"""Experiment configs: load ``experiments/<file>.py:<arg>``, apply ``--config.<field>=v``, validate.

Configs are ml-collections ``ConfigDict``s built by each experiment file's ``get_config(arg)`` from
``hebijax.configs.base_config()``. This module is the one place that turns user input into a
checked config. Every error is a ``ConfigError`` whose one-line message names the field, the value
given and what is allowed, so the CLI can print it without a traceback.
"""

from __future__ import annotations

import ast
import importlib.util
import pathlib
import shlex
from collections.abc import Iterable, Sequence

import ml_collections


class ConfigError(ValueError):
    """A bad experiment config; the message is one line naming the field."""


def load_experiment(spec: str) -> ml_collections.ConfigDict:
    """``path/to/file.py[:arg]`` -> the locked config of that file's ``get_config(arg)``."""
    path_text, _, arg = spec.partition(":")
    path = pathlib.Path(path_text)
    if path.suffix != ".py" or not path.is_file():
        known = sorted(p.name for p in pathlib.Path("experiments").glob("[!_]*.py"))
        raise ConfigError(f"--config={spec!r}: no such experiment file; known: {known}")
    module_spec = importlib.util.spec_from_file_location(f"_hebijax_exp_{path.stem}", path)
    module = importlib.util.module_from_spec(module_spec)
    module_spec.loader.exec_module(module)
    if not hasattr(module, "get_config"):
        raise ConfigError(f"--config={spec!r}: {path} defines no get_config(arg)")
    try:
        cfg = module.get_config(arg or None)
    except ConfigError:
        raise
    except (ValueError, TypeError, KeyError) as err:
        raise ConfigError(f"--config={spec!r}: {err}") from None
    cfg.lock()
    return cfg


def parse_value(raw: str):
    """A command-line value: a Python literal where it parses (1, 0.5, True), else a string."""
    text = raw.strip()
    lowered = text.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def override_flag(dotted: str, value) -> str:
    """The shell-quoted ``--config.dotted=value`` that sets `value` back (parse_value's
    inverse): a string as itself, anything else as its Python literal, e.g.
    ``'--config.arms=base;g:x=1'`` or ``'--config.agent.critic_torso=[400, 400]'``."""
    text = value if isinstance(value, str) else repr(value)
    return shlex.quote(f"--config.{dotted}={text}")


def apply_overrides(cfg: ml_collections.ConfigDict, overrides: Iterable[tuple[str, str]]) -> None:
    """Set ``field.sub=value`` pairs in place; unknown fields and wrong types raise ConfigError."""
    for dotted, raw in overrides:
        parent, leaf = _resolve_parent(cfg, dotted)
        value = parse_value(raw)
        current = parent[leaf]
        if isinstance(current, ml_collections.ConfigDict):
            raise ConfigError(
                f"config.{dotted}: is a section; set one of its fields: {_keys(current)}"
            )
        if isinstance(value, int) and not isinstance(value, bool) and isinstance(current, float):
            value = float(value)
        if isinstance(current, str) and not isinstance(value, str):
            value = raw.strip()
        try:
            parent[leaf] = value
        except (TypeError, ValueError) as err:
            kind = type(current).__name__
            raise ConfigError(f"config.{dotted}={raw!r}: expected {kind} ({err})") from None


def _resolve_parent(cfg: ml_collections.ConfigDict, dotted: str):
    parts = dotted.split(".")
    node, path = cfg, "config"
    for part in parts[:-1]:
        if part not in node:
            raise ConfigError(
                f"config.{dotted}: unknown field {part!r} in {path}; known: {_keys(node)}"
            )
        node, path = node[part], f"{path}.{part}"
        if not isinstance(node, ml_collections.ConfigDict):
            raise ConfigError(f"config.{dotted}: {path} is a value, not a section")
    if parts[-1] not in node:
        raise ConfigError(
            f"config.{dotted}: unknown field {parts[-1]!r} in {path}; known: {_keys(node)}"
        )
    return node, parts[-1]


def _keys(node: ml_collections.ConfigDict) -> list[str]:
    return sorted(node.keys())


def split_cli(argv: Sequence[str]) -> tuple[str | None, list[tuple[str, str]], dict[str, str]]:
    """argv -> (config spec, [(field, value)] overrides in order, other ``--flag=value`` pairs)."""
    spec, overrides, flags = None, [], {}
    args = list(argv)
    while args:
        arg = args.pop(0)
        if not arg.startswith("--"):
            raise ConfigError(
                f"unexpected argument {arg!r}; use --config=FILE.py:ARG --workdir=DIR"
            )
        name, eq, value = arg[2:].partition("=")
        if not eq:
            if not args or args[0].startswith("--"):
                flags[name] = "true"
                continue
            value = args.pop(0)
        if name == "config":
            spec = value
        elif name.startswith("config."):
            if spec is None:
                raise ConfigError(f"--{name} given before --config=FILE.py: put --config first")
            overrides.append((name[len("config.") :], value))
        else:
            flags[name] = value
    return spec, overrides, flags


def parse_arg(arg: str | None, names: tuple[str, ...], defaults: tuple[str, ...]) -> dict[str, str]:
    """An experiment's ``:arg`` text, comma-separated positional values with named meanings.

    ``parse_arg("daisy4,walk_forward", ("creature", "task"), ("daisy4", "stand_upright"))`` ->
    ``{"creature": "daisy4", "task": "walk_forward"}``; missing trailing values take the defaults.
    """
    values = [v.strip() for v in arg.split(",")] if arg else []
    if len(values) > len(names):
        raise ConfigError(f"config arg {arg!r}: expected at most {len(names)} values {names}")
    values += list(defaults[len(values) :])
    return dict(zip(names, values, strict=True))
