"""python -m agents.enjoy: one episode of a strategy or a saved model, as a GIF and its
metrics; a model without --map/--agents plays on its run's map and team."""

from __future__ import annotations

import json

import pytest
import yaml
from PIL import Image

from agents.enjoy import main
from agents.training.config import config_for_map


def gif_frames(path) -> int:
    with Image.open(path) as im:
        assert im.format == "GIF"
        return im.n_frames


def test_a_strategy_plays_and_its_metrics_are_printed(tmp_path, capfd):
    out = tmp_path / "enjoy"
    argv = ["--map", "lab", "--agents", "2", "--policy", "CR", "--horizon", "60"]
    assert main([*argv, "--frames", "8", "-o", str(out)]) == 0
    line = capfd.readouterr().out.strip()
    assert line.startswith("lab, 2 agents, CR, 60 s: AGI ") and line.endswith("lab-CR.gif")
    record = json.loads((out / "lab-CR-metrics.json").read_text())
    assert f"AGI {record['agi']:.1f} s, WI {record['wi']:.1f} s" in line
    assert record["n_agents"] == 2 and record["horizon"] == 60 and record["seed"] == 0
    # topo_gym.demo's recorder: exactly --frames frames, evenly spaced in simulated time
    assert gif_frames(out / "lab-CR.gif") == 8
    # same seed, same episode
    assert main([*argv, "--frames", "8", "-o", str(tmp_path / "again")]) == 0
    again = json.loads((tmp_path / "again" / "lab-CR-metrics.json").read_text())
    assert {k: v for k, v in again.items() if k != "gif"} == {
        k: v for k, v in record.items() if k != "gif"
    }


def test_a_model_plays_on_its_runs_map_and_team(tmp_path, capfd):
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.training.train import _make_env

    run = tmp_path / "run"
    run.mkdir()
    cfg = config_for_map("lab", 3, {"env.horizon": 40})
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    venv = DummyVecEnv([_make_env(cfg["env"], 0)])
    MaskablePPO("MultiInputPolicy", venv, n_steps=8, batch_size=8, seed=0).save(run / "model.zip")
    out = tmp_path / "enjoy"
    assert main(["--policy", f"ppo:{run / 'model.zip'}", "--frames", "4", "-o", str(out)]) == 0
    line = capfd.readouterr().out.strip()
    assert line.startswith(f"lab, 3 agents, ppo:{run / 'model.zip'}, 40 s: AGI ")
    assert gif_frames(out / "lab-ppo.gif") == 4
    # --map and --agents win over the run's
    assert (
        main(
            [
                "--policy",
                f"ppo:{run / 'model.zip'}",
                "--map",
                "office",
                "--agents",
                "1",
                "--frames",
                "4",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    assert capfd.readouterr().out.startswith("office, 1 agents, ppo:")


def test_a_mixed_run_plays_its_first_map_and_team_size(tmp_path, capfd):
    from sb3_contrib import MaskablePPO

    from agents.training.train import _make_env

    run = tmp_path / "run"
    run.mkdir()
    cfg = config_for_map(["lab", "office"], [2, 3], {"env.horizon": 40})
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    one = {**cfg["env"], "map": "lab", "n_agents": 2}
    MaskablePPO("MultiInputPolicy", _make_env(one, 0)(), n_steps=8, batch_size=8, seed=0).save(
        run / "model.zip"
    )
    model = f"ppo:{run / 'model.zip'}"
    assert main(["--policy", model, "--frames", "2", "-o", str(tmp_path / "out")]) == 0
    assert capfd.readouterr().out.startswith(f"lab, 2 agents, {model}, 40 s: AGI ")
    argv = ["--policy", model, "--agents", "3", "--frames", "2", "-o", str(tmp_path / "o2")]
    assert main(argv) == 0
    assert capfd.readouterr().out.startswith(f"lab, 3 agents, {model}, 40 s: AGI ")


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--policy", "CR"], "give --map and --agents"),
        (["--policy", "CR", "--map", "offce", "--agents", "2"], "did you mean 'office'"),
        (["--policy", "CRR", "--map", "lab", "--agents", "2"], "unknown policy 'CRR'"),
        (["--policy", "ppo:nothing/model.zip", "--map", "lab", "--agents", "2"], "no such model"),
        (["--policy", "CR", "--map", "lab", "--agents", "2", "--frames", "0"], "--frames"),
        (["--map", "lab"], "the following arguments are required: --policy"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capfd, args, words):
    assert main([*args, "-o", str(tmp_path / "out")]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err, err
    assert not (tmp_path / "out").exists()
