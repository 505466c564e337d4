"""Learning guards without a GPU (slow: `make test-slow`, not in CI).

The paper learns Daisy4 StandUpright in under 20 episodes (Table 1). With the default
hyper-parameters (the same for every creature and task), one seed must meet the evaluation
protocol's threshold within 2 x 20 episodes. The run ends at the threshold
(config.stop_after_met=0), which also checks that stop on a real run.
"""

import json
import pathlib

import pytest

from hebijax import train

EXPERIMENTS = pathlib.Path(__file__).resolve().parents[1] / "experiments"


@pytest.mark.slow
def test_daisy4_stand_upright_reaches_threshold_within_40_episodes(tmp_path):
    code = train.cli(
        [
            f"--config={EXPERIMENTS / 'single_task.py'}:daisy4,stand_upright",
            "--config.num_seeds=1",
            "--config.budget_episodes=40",
            "--config.stop_after_met=0",
            f"--workdir={tmp_path}",
        ]
    )
    assert code == 0
    results = json.loads((tmp_path / "results.json").read_text())
    reached = results["lanes"][0]["tasks"]["stand_upright"]["episodes_to_threshold"]
    assert reached is not None and reached <= 40, results["lanes"][0]["tasks"]
    assert results["meta"]["episodes"] == reached  # ended where the threshold was met
