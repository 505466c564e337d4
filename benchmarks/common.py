"""Shared benchmark plumbing: device/version header, timing, Markdown tables, RESULTS.md appends."""

from __future__ import annotations

import argparse
import datetime
import os
import pathlib
import platform
import shlex
import sys
import time
from collections.abc import Callable, Sequence

RESULTS = pathlib.Path(__file__).with_name("RESULTS.md")


def device_header() -> str:
    """Card, versions, date and the exact command, for every RESULTS.md section."""
    import jax
    import mujoco

    dev = jax.devices()[0]
    kind = getattr(dev, "device_kind", dev.platform)
    try:
        import importlib.metadata as md

        from mujoco import mjx  # noqa: F401

        mjx_version = md.version("mujoco-mjx")
    except Exception:  # noqa: BLE001 - a header must never fail the benchmark
        mjx_version = "n/a"
    try:
        from mujoco.mjx import warp as mjx_warp

        warp = f", warp-lang {mjx_warp.warp.__version__}" if mjx_warp.WARP_INSTALLED else ""
    except Exception:  # noqa: BLE001
        warp = ""
    try:  # what experiments' default physics_impl="auto" runs here (flat terrain)
        from hebijax import creatures

        auto = (
            f"- physics_impl 'auto' here: {creatures.resolve_physics_impl('auto')} (what a built "
            "experiment runs; a script that picks its own impl names it in its rows)\n"
        )
    except Exception:  # noqa: BLE001
        auto = ""
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    cmd = " ".join(shlex.quote(a) for a in [pathlib.Path(sys.executable).name, *sys.argv])
    return (
        f"- date: {now}\n- device: {dev.platform} / {kind} (x{jax.device_count()}), host "
        f"{platform.processor() or platform.machine()}\n- versions: python "
        f"{platform.python_version()}, jax {jax.__version__}, mujoco {mujoco.__version__}, "
        f"mujoco-mjx {mjx_version}{warp}\n"
        f"{auto}- XLA_FLAGS: `{os.environ.get('XLA_FLAGS', '') or '(none)'}`\n"
        f"- HEBIJAX_WARP_FAST_KEY: `{os.environ.get('HEBIJAX_WARP_FAST_KEY', '') or '(unset)'}` "
        "(hebijax.warp_ffi)\n"
        f"- command: `{cmd}`\n"
    )


def timeit(fn: Callable[[], object], repeats: int = 3) -> float:
    """Median wall time of fn() (which must block until its result is ready)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return sorted(times)[len(times) // 2]


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:,.3g}" if abs(v) < 1000 else f"{v:,.0f}"
        return str(v)

    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def append_results(title: str, body: str, path: pathlib.Path = RESULTS) -> None:
    section = f"\n## {title}\n\n{device_header()}\n{body}"
    print(section)
    if not path.exists():
        path.write_text(
            "# Benchmark results\n\nEvery number below was measured by the script and "
            "command in its section.\n"
        )
    with open(path, "a") as f:
        f.write(section)


def emit(title: str, body: str, no_write: bool) -> None:
    """Print the section (--no-write) or append it to RESULTS.md (which prints it too)."""
    if no_write:
        print(body)
    else:
        append_results(title, body)


def ints(text: str) -> list[int]:
    """'1,8,64' -> [1, 8, 64] (argparse type for size lists)."""
    try:
        values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{text!r}: need comma-separated integers, e.g. 1,8,64") from None
    if not values or min(values) < 1:
        raise ValueError(f"{text!r}: need comma-separated integers >= 1")
    return values


def add_set_option(parser) -> None:
    """`--set FIELD=VALUE`, repeatable: config overrides for `build_experiment`'s `raw`."""

    def field_value(text: str) -> str:
        if "=" not in text:
            raise argparse.ArgumentTypeError(
                f"{text!r}: expected FIELD=VALUE, e.g. env.n_substeps=5"
            )
        return text

    parser.add_argument(
        "--set",
        action="append",
        default=[],
        type=field_value,
        metavar="FIELD=VALUE",
        help="config override, repeatable, e.g. env.n_substeps=5 or physics_opt=ls_iterations=4",
    )


def force_cpu_devices(num: int) -> None:
    """Split the host CPU into `num` JAX devices; must run before jax is imported."""

    if "jax" in sys.modules:
        raise RuntimeError("force_cpu_devices must be called before jax is imported")
    flags = os.environ.get("XLA_FLAGS", "")
    os.environ["XLA_FLAGS"] = f"{flags} --xla_force_host_platform_device_count={num}".strip()
    os.environ["JAX_PLATFORMS"] = "cpu"


def aot_compile(jitted, *args) -> tuple[Callable, float, float]:
    """(compiled fn, trace+lower seconds, XLA compile seconds) of a jitted fn at these args."""
    start = time.perf_counter()
    lowered = jitted.lower(*args)
    mid = time.perf_counter()
    compiled = lowered.compile()
    return compiled, mid - start, time.perf_counter() - mid


def tree_bytes(tree) -> int:
    """Bytes held by the arrays of a pytree (global sizes)."""
    import jax

    return sum(int(x.size) * x.dtype.itemsize for x in jax.tree.leaves(tree))


def device_memory() -> dict[str, int] | None:
    """`memory_stats()` of device 0 (bytes_in_use, peak_bytes_in_use, ...) or None (CPU)."""
    import jax

    try:
        stats = jax.devices()[0].memory_stats()
    except Exception:  # noqa: BLE001 - not every backend has it
        return None
    return dict(stats) if stats else None


def build_experiment(spec: str, overrides: dict[str, object], raw: Sequence[str] = ()):
    """`experiments/<file>.py:<arg>` with `config.<field>=value` overrides -> Experiment.

    `raw` items are command-line style "field=value" strings (e.g. "env.n_substeps=5"), applied
    after `overrides` exactly as `hebijax.train --config.field=value` would apply them.
    """
    from hebijax import configs
    from hebijax.config import apply_overrides, load_experiment
    from hebijax.experiment import build

    root = pathlib.Path(__file__).resolve().parents[1]
    path, _, arg = spec.partition(":")
    cfg = load_experiment(f"{root / path}:{arg}" if arg else str(root / path))
    apply_overrides(
        cfg, [(k, repr(v) if isinstance(v, str) else str(v)) for k, v in overrides.items()]
    )
    apply_overrides(cfg, [tuple(item.split("=", 1)) for item in raw])
    return build(cfg, configs.validate(cfg))
