"""The benchmarks' shared `--set FIELD=VALUE` option: end_to_end.py and peer.py (whose Brax side
runs our env, built by end_to_end.experiment from the same args) parse it alike."""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks"))
import end_to_end  # noqa: E402
import peer  # noqa: E402  (imports brax only when run)


@pytest.mark.parametrize("module", [end_to_end, peer])
def test_set_is_repeatable_and_defaults_to_none(module):
    assert module.parse([]).set == []
    args = module.parse(["--set", "env.n_substeps=5", "--set", "physics_opt=ls_iterations=4"])
    assert args.set == ["env.n_substeps=5", "physics_opt=ls_iterations=4"]


@pytest.mark.parametrize("module", [end_to_end, peer])
def test_set_without_equals_is_refused_with_the_form(module, capsys):
    with pytest.raises(SystemExit):
        module.parse(["--set", "env.n_substeps"])
    err = capsys.readouterr().err
    assert "--set" in err and "'env.n_substeps': expected FIELD=VALUE" in err


def test_trace_steps_option_and_its_table_by_hand():
    assert end_to_end.parse([]).trace_steps == 0
    with pytest.raises(SystemExit):
        end_to_end.parse(["--trace-steps", "-1"])
    summary = {"kernels": 2000.0, "busy_ms": 6.0, "busy_share": 0.75, "gap_us": 1.0}
    gaps = {"idle_ms": 2.0, "long": 6.0, "long_ms": 1.5, "top": [("mul_m_kernel", 4.0, 0.5)]}
    trace = {"wall_ms": 8.0, "summary": summary, "kinds": {"warp": (900.0, 3.0)},
             "gaps": gaps, "dtoh": 6.0, "gpu": True}  # fmt: skip
    text = end_to_end.trace_text([{"creature": "daisy4", "E": 3, "trace": trace}])
    assert "| daisy4 E = 3 | 8 | 2,000 | 6 | 0.75 | 1 | 6 |" in text  # dtoh: 6 syncs per step
    assert "| daisy4 E = 3 | warp | 900 | 3 |" in text
    assert "| daisy4 E = 3: before mul_m_kernel |  | 4 | 0.5 |" in text
    assert end_to_end.trace_text([{"creature": "daisy4", "E": 3, "trace": None}]) == ""


def test_physics_timed_leaves_the_first_call_untimed(monkeypatch):
    # A program's first call also loads Warp's modules and captures its CUDA graphs; with
    # --reps 2 a timed first call was the reported median. Here the first call sleeps 0.3 s.
    import time

    import common
    import physics

    calls = []

    def compiled(x):
        calls.append(x)
        time.sleep(0.3 if len(calls) == 1 else 0.0)
        return x

    monkeypatch.setattr(common, "aot_compile", lambda fn, *args: (compiled, 0.5, 1.5))
    lower_s, compile_s, run_s = physics.timed(None, lambda: (1,), reps=2)
    assert (lower_s, compile_s) == (0.5, 1.5)
    assert len(calls) == 3 and run_s < 0.1
