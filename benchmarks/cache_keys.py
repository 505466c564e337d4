"""Which tests' compiled programs miss JAX's persistent compilation cache from one run to the next.

A warm CI run of the same commit took 686 s once and 868 s another time on the same 2-core
machine and cache (2026-12-17). Some programs got a new cache key in a later run, so they were
compiled again (up to ~100 s each on this CPU). This tool named them, and a diff of two dumped
module texts found the cause: stale JAX staging caches (see `_fresh_trace_caches` in
tests/conftest.py, which fixed it).

As a pytest plugin it logs, for every XLA compile, the test running, the module name and the
persistent-cache key, one TSV row each, to $CACHE_KEYS_DIR/keys_<pid>.tsv (default
/tmp/cache_keys/<tag>, tag from $CACHE_KEYS_TAG, default "run"). With CACHE_KEYS_DUMP=1 it also
writes the module text (no debug info, constants in full) of programs over 200 kB, one file per
key, so that two keys of one program can be diffed.

    export PYTHONPATH=benchmarks
    CACHE_KEYS_TAG=a .venv/bin/python -m pytest -p cache_keys -n 2 --dist loadgroup
    CACHE_KEYS_TAG=b .venv/bin/python -m pytest -p cache_keys -n 2 --dist loadgroup
    python benchmarks/cache_keys.py /tmp/cache_keys/a /tmp/cache_keys/b

It wraps `jax._src.compiler._get_cache_key` (a private function of jax 0.10): a diagnostic, not
part of the package; it observes and changes nothing.
"""

from __future__ import annotations

import collections
import os
import pathlib
import sys

_TEST = {"id": "collection"}
_DUMP_MIN_CHARS = 200_000


def _out_dir() -> pathlib.Path:
    base = os.environ.get("CACHE_KEYS_DIR", "/tmp/cache_keys")
    return pathlib.Path(base) / os.environ.get("CACHE_KEYS_TAG", "run")


def _install() -> None:
    import jax._src.compiler as compiler
    from jax._src.lib.mlir import ir

    original = compiler._get_cache_key
    out = _out_dir()
    out.mkdir(parents=True, exist_ok=True)
    log = out / f"keys_{os.getpid()}.tsv"
    dump = os.environ.get("CACHE_KEYS_DUMP") == "1"

    def logged(*args, **kwargs):
        key = original(*args, **kwargs)
        module = kwargs["computation"]
        name = ir.StringAttr(module.operation.attributes["sym_name"]).value
        with log.open("a") as f:
            f.write(f"{_TEST['id']}\t{name}\t{key}\n")
        if dump and key:
            path = out / f"{name}-{key[-16:]}.mlir"
            if not path.exists():
                text = module.operation.get_asm(enable_debug_info=False, large_elements_limit=None)
                if len(text) > _DUMP_MIN_CHARS:
                    path.write_text(text)
        return key

    compiler._get_cache_key = logged


def pytest_configure(config):
    _install()


def pytest_runtest_setup(item):
    _TEST["id"] = item.nodeid


def read_keys(run_dir: pathlib.Path) -> dict[tuple[str, str], set[str]]:
    """{(test id, module name): {cache keys}} over every keys_*.tsv of one run."""
    keys: dict[tuple[str, str], set[str]] = collections.defaultdict(set)
    for path in sorted(pathlib.Path(run_dir).glob("keys_*.tsv")):
        for line in path.read_text().splitlines():
            test, module, key = line.split("\t")
            keys[(test, module)].add(key)
    return keys


def changed_keys(a: dict, b: dict) -> list[tuple[str, str, set[str], set[str]]]:
    """(test, module, keys only in a, keys only in b) for every program both runs compiled whose
    keys differ, sorted by test then module."""
    rows = []
    for test, module in sorted(a.keys() & b.keys()):
        only_a, only_b = (
            a[(test, module)] - b[(test, module)],
            b[(test, module)] - a[(test, module)],
        )
        if only_a or only_b:
            rows.append((test, module, only_a, only_b))
    return rows


def _short(keys: set[str]) -> str:
    """The keys' last 12 hex digits, sorted and comma-joined; "-" for none."""
    return ",".join(sorted(k[-12:] for k in keys)) or "-"


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python benchmarks/cache_keys.py RUN_DIR_A RUN_DIR_B", file=sys.stderr)
        return 2
    a, b = (read_keys(pathlib.Path(p)) for p in argv)
    rows = changed_keys(a, b)
    for test, module, only_a, only_b in rows:
        print(f"{test}\t{module}\ta:{_short(only_a)}\tb:{_short(only_b)}")
    print(f"{len(rows)} of {len(a.keys() & b.keys())} (test, program) pairs changed key")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
