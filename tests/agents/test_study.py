"""agents.study: the table and check writer on hand-made rows (exact output), and one
tiny end-to-end study (a few hundred training steps, 2 seeds, 120 s)."""

from __future__ import annotations

import shutil

import pytest
import yaml

from agents.study import cell_line, compare, item1, item2, main, study, table
from agents.training.train import saved_steps, train


def row(m: str, k: int, policy: str, seed: int, agi: float, **extra) -> dict:
    return {"map": m, "n_agents": k, "policy": policy, "seed": seed, "agi": agi,
            "wi": 2 * agi, "horizon": 3600.0, **extra}  # fmt: skip


#: office, seeds 0..2: with 1 agent the model is 1.048x TSP (the best) and below the rest;
#: with 2 agents 1.088x CR (the best), above CR and HCR
AGI = {
    (1, "ppo:office"): (100, 110, 120),
    (1, "TSP"): (105, 100, 110),
    (1, "CR"): (150, 160, 170),
    (1, "HCR"): (140, 150, 160),
    (1, "RAND"): (300, 310, 320),
    (2, "ppo:office"): (60, 62, 64),
    (2, "TSP"): (60, 60, 60),
    (2, "CR"): (55, 57, 59),
    (2, "HCR"): (58, 58, 58),
    (2, "RAND"): (100, 100, 100),
}
ROWS = [
    row("office", k, p, s, v, never_visited=3 if (k, p, s) == (1, "CR", 0) else 0)
    for (k, p), values in AGI.items()
    for s, v in enumerate(values)
]
STRATEGIES = ["RAND", "CR", "HCR", "TSP"]


def test_table_exact():
    assert table(ROWS, "office", [1, 2], ["ppo:office", "TSP", "CR"], "agi") == [
        "AGI (s) on office: mean ± 95 % CI over 3 seeds (0..2), horizon 3600 s.",
        "",
        "| AGI (s) | 1 agent | 2 agents |",
        "|---|---|---|",
        "| ppo:office | 110.0 ± 24.8 | 62.0 ± 5.0 |",
        "| TSP | **105.0 ± 12.4** | 60.0 ± 0.0 |",
        "| CR | 160.0 ± 24.8 † | **57.0 ± 5.0** |",
        "",
    ]


def test_ratio_and_paired_difference():
    one = compare(ROWS, "ppo:office", "office", 1, STRATEGIES)
    assert (one.best, round(one.ratio, 4)) == ("TSP", 1.0476)
    assert one.diffs == [-5.0, 10.0, 10.0]  # model - TSP per seed
    two = compare(ROWS, "ppo:office", "office", 2, STRATEGIES)
    assert (two.best, two.diffs) == ("CR", [5.0, 5.0, 5.0])
    assert compare(ROWS, "ppo:office", "office", 4, STRATEGIES) is None
    assert cell_line(one) == (
        "- 1 agent: model / best strategy (TSP) AGI 1.048; paired difference model - TSP "
        "+5.0 ± 21.5 s, model lower on 1 of 3 seeds; lower than RAND yes, CR yes, HCR yes; "
        "lower than every strategy but MSP, TSP: yes; within 1.10x: yes, within 1.05x: yes"
    )
    assert cell_line(two) == (
        "- 2 agents: model / best strategy (CR) AGI 1.088; paired difference model - CR "
        "+5.0 ± 0.0 s, model lower on 0 of 3 seeds; lower than RAND yes, CR no, HCR no; "
        "lower than every strategy but MSP, TSP: no; within 1.10x: yes, within 1.05x: no"
    )


def test_item1_pass_and_fail():
    one, two = (compare(ROWS, "ppo:office", "office", k, STRATEGIES) for k in (1, 2))
    assert item1([one]) == [
        "- must show: lower mean AGI than RAND, CR, HCR in every cell: **PASS** "
        "(worst: 0.733x the mean AGI of HCR, 1 agent)",
        "- must show: within 1.10x of the best strategy in every cell: **PASS** "
        "(worst: 1.048x the mean AGI of TSP, 1 agent)",
        "- target: lower than every strategy but MSP, TSP in every cell: **PASS** "
        "(worst: 0.733x the mean AGI of HCR, 1 agent)",
        "- target: within 1.05x of the best strategy in every cell: **PASS** "
        "(worst: 1.048x the mean AGI of TSP, 1 agent)",
    ]
    assert item1([one, two]) == [
        "- must show: lower mean AGI than RAND, CR, HCR in every cell: **FAIL** "
        "(worst: 1.088x the mean AGI of CR, 2 agents)",
        "- must show: within 1.10x of the best strategy in every cell: **PASS** "
        "(worst: 1.088x the mean AGI of CR, 2 agents)",
        "- target: lower than every strategy but MSP, TSP in every cell: **FAIL** "
        "(worst: 1.088x the mean AGI of CR, 2 agents)",
        "- target: within 1.05x of the best strategy in every cell: **FAIL** "
        "(worst: 1.088x the mean AGI of CR, 2 agents)",
    ]


def test_item2_counts_maps_below_cr_and_hcr():
    maps = [f"m{i}" for i in range(1, 8)]
    rows = []
    for m in maps:
        for k, lost in ((2, {"m7"}), (4, {"m6", "m7"})):
            rows += [row(m, k, "CR", 0, 100), row(m, k, "HCR", 0, 90)]
            # lost: below CR but not HCR with 2 agents, level with HCR (not lower) with 4
            rows.append(row(m, k, "ppo:generalist", 0, (95 if k == 2 else 90) if m in lost else 80))
    assert item2(rows, "ppo:generalist", maps, ["CR", "HCR", "TSP"]) == [
        "- 2 agents: lower mean AGI than CR and HCR on 6 of 7 maps (need 6): **PASS**; not on m7",
        "- 4 agents: lower mean AGI than CR and HCR on 5 of 7 maps (need 6): **FAIL**; "
        "not on m6, m7",
    ]


TINY = {
    "description": "tiny test model",
    "defaults": {"seed": 0, "total_timesteps": 128, "n_envs": 1, "checkpoint_every": 1000,
                 "progress_bar": False, "eval_every": 64, "eval_episodes": 1,
                 "baselines": ["CR"]},
    "env": {"map": "office", "n_agents": 1, "horizon": 60},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}},
}  # fmt: skip


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """models/office.zip, .yaml and .csv of a tiny training run."""
    tmp = tmp_path_factory.mktemp("study")
    (tmp / "cfg.yaml").write_text(yaml.safe_dump(TINY))
    train(tmp / "cfg.yaml", tmp / "run")
    folder = tmp / "models"
    folder.mkdir()
    shutil.copyfile(tmp / "run" / "model.zip", folder / "office.zip")
    shutil.copyfile(tmp / "run" / "config.yaml", folder / "office.yaml")
    shutil.copyfile(tmp / "run" / "evaluations.csv", folder / "office.csv")
    return folder


def test_tiny_study_end_to_end(models, tmp_path):
    doc = tmp_path / "docs" / "results.md"
    kwargs = {"out": tmp_path / "out", "doc": doc, "seeds": 2, "horizon": 120.0,
              "only": ["office"], "strategies": ["CR", "TSP"], "workers": 1, "progress": False}  # fmt: skip
    summary = study(models, **kwargs)
    assert summary.startswith(f"{doc}: 18 runs (18 made now), 1 model(s)")
    text = doc.read_text()
    assert "| ppo:office | " in text and "| CR | " in text and "| TSP | " in text
    assert "over 2 seeds (0..1), horizon 120 s" in text
    assert f"| office | {saved_steps(models / 'office.zip'):,} (`" in text  # and its sha256
    assert " | [office.yaml](" in text
    assert "Summary of office (item 1):" in text
    assert text.count("**PASS**") + text.count("**FAIL**") == 4  # item 1's checks
    assert "AGI on the fixed validation seeds, logged during training" in text
    for png in ("office-agi.png", "office-curve.png"):
        assert (doc.parent / "results" / png).read_bytes()[:4] == b"\x89PNG"
    assert "generalist" not in text.split("## Learning curves")[1]
    # resumed: nothing run again; a missing learning curve is said, not an error
    (models / "office.csv").rename(models / "office.csv.away")
    try:
        assert "(0 made now)" in study(models, **kwargs)
    finally:
        (models / "office.csv.away").rename(models / "office.csv")
    assert "office: no learning curve" in doc.read_text()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (
            ["--only", "office", "--models", "{tmp}/none"],
            "office.zip: no such model; make train-all",
        ),
        (["--only", "ofice"], "--only ofice: not a model; did you mean 'office'?"),
        (["--seeds", "0", "--only", "office", "--models", "{models}"], "--seeds must be"),
        (["--horizon", "nan", "--only", "office", "--models", "{models}"], "--horizon must be"),
    ],
)
def test_bad_input_one_line_exit_2(args, words, models, tmp_path, capfd):
    args = [a.format(tmp=tmp_path, models=models) for a in args]
    assert main([*args, "--doc", str(tmp_path / "r.md"), "--out", str(tmp_path / "o")]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err, err
    assert not (tmp_path / "r.md").exists()
