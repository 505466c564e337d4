"""Test set-up: CPU only, exact float32 matmuls, a persistent compile cache, tiny fixtures."""

import os
import pathlib

# Must happen before jax is imported anywhere in the test session.
os.environ.setdefault("JAX_PLATFORMS", "cpu")
os.environ.setdefault("MUJOCO_GL", "egl")
_ROOT = pathlib.Path(__file__).resolve().parents[1]
os.environ.setdefault(
    "JAX_COMPILATION_CACHE_DIR", str(pathlib.Path.home() / ".cache" / "hebijax" / "jax")
)

import signal  # noqa: E402

import jax  # noqa: E402
import pytest  # noqa: E402

jax.config.update("jax_platforms", "cpu")
jax.config.update("jax_default_matmul_precision", "highest")
jax.config.update("jax_compilation_cache_dir", os.environ["JAX_COMPILATION_CACHE_DIR"])
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)

ROOT = _ROOT


def _fresh_trace_caches() -> None:
    """Empty JAX's staging caches (traced jaxprs), keeping every compiled executable.

    Without this a program's module text, and so its persistent-cache key, depended on what the
    process traced before: a cached outer jaxpr (e.g. `jnp.remainder` on i32[1]) can still hold
    an inner `_where` jaxpr that the LRU has since evicted, so a later trace gets a second copy
    of that function and one more private function in the module. Under `-n 2` the tests before
    a program differ from run to run, so 1-8 programs a run were compiled again (up to ~100 s
    each on the 2-core CI machine; `benchmarks/cache_keys.py` names them). Traced from empty
    staging caches, a program lowers as in a fresh process, whatever ran before. Compiled
    functions stay cached (their C++ fast path), so `functools.cache`d programs are not
    retraced. `jax._src.util.clear_all_caches` is private (jax 0.10; `jax.clear_caches()`
    would also drop the compiled executables); without it, this does nothing.
    """
    from jax._src import util

    clear = getattr(util, "clear_all_caches", None)
    if clear is not None:
        clear()


@pytest.hookimpl(wrapper=True)
def pytest_fixture_setup(fixturedef, request):
    if fixturedef.scope != "function":  # session and module fixtures trace shared programs
        _fresh_trace_caches()
    return (yield)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    _fresh_trace_caches()  # after the fixtures, right before the test body
    return (yield)


@pytest.fixture
def key():
    """A deterministic PRNG key; tests that need several split it."""
    return jax.random.key(0)


@pytest.fixture(scope="session")
def repo_root() -> pathlib.Path:
    return ROOT


def build_tiny_run(base: pathlib.Path) -> pathlib.Path:
    """The tiny training run (experiments/tiny.py: daisy4 stand_upright, 2 lanes, 4 x 20 steps)
    under base/hebijax_tiny_runs/tiny, trained once; train's signal handlers are put back."""
    from hebijax import train

    workdir = base / "hebijax_tiny_runs" / "tiny"
    if not (workdir / "results.json").exists():
        handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            tiny = f"--config={ROOT / 'experiments' / 'tiny.py'}"
            assert train.cli([tiny, f"--workdir={workdir}"]) == 0
        finally:
            for s, h in handlers.items():
                signal.signal(s, h)
    return workdir


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> pathlib.Path:
    """One tiny run per test session, shared by the render and notebook tests. Under
    pytest-xdist the workers share it: the first to get the lock trains it (~2.5 min on a cold
    2-core CI machine, most of it XLA compile), the others wait for it and read it."""
    import fcntl

    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the root that all workers' temp dirs share
    with open(base / "hebijax_tiny_run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            return build_tiny_run(base)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
