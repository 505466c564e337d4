"""benchmarks/cache_keys.py: which (test, program) pairs changed cache key between two runs."""

import importlib.util
import pathlib

import jax

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "cache_keys.py"
_SPEC = importlib.util.spec_from_file_location("cache_keys", _PATH)
cache_keys = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(cache_keys)


def _run(tmp_path, name, files):
    run = tmp_path / name
    run.mkdir()
    for i, rows in enumerate(files):
        (run / f"keys_{i}.tsv").write_text("".join("\t".join(r) + "\n" for r in rows))
    return cache_keys.read_keys(run)


def test_changed_keys_by_hand(tmp_path, capsys):
    # Run a (two workers): t1 compiles jit_step twice with one key and jit_run once; t2 compiles
    # jit_chunk. Run b: t1's jit_step got a second key, t2's jit_chunk a new one, and t3 is only
    # in b (not compared).
    a = _run(tmp_path, "a", [[("t1", "jit_step", "k1"), ("t1", "jit_run", "k2")],
                             [("t1", "jit_step", "k1"), ("t2", "jit_chunk", "k3")]])  # fmt: skip
    b = _run(tmp_path, "b", [[("t1", "jit_step", "k1"), ("t1", "jit_step", "k4")],
                             [("t1", "jit_run", "k2"), ("t2", "jit_chunk", "k5"),
                              ("t3", "jit_x", "k6")]])  # fmt: skip
    assert a[("t1", "jit_step")] == {"k1"}
    assert cache_keys.changed_keys(a, b) == [
        ("t1", "jit_step", set(), {"k4"}),
        ("t2", "jit_chunk", {"k3"}, {"k5"}),
    ]
    assert cache_keys.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "2 of 3 (test, program) pairs changed key"
    assert cache_keys.main([]) == 2


def test_fresh_trace_caches_empties_the_staging_caches(request):
    # conftest.py calls this before each test body, so that a program's module text (and cache
    # key) does not depend on which tests ran before it in the worker. If a JAX upgrade drops or
    # changes `jax._src.util.clear_all_caches`, the hook silently does nothing: this fails.
    from jax._src import pjit

    fresh_trace_caches = request.config.pluginmanager.get_plugin(
        str(pathlib.Path(__file__).with_name("conftest.py"))
    )._fresh_trace_caches
    jax.jit(lambda x: x + 1.0)(1.0)
    assert pjit._infer_params_cached.cache_info().currsize >= 1
    fresh_trace_caches()
    assert pjit._infer_params_cached.cache_info().currsize == 0
