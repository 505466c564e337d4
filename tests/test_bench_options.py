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
