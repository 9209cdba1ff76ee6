"""The hyperparameter search (baselines.search) on a tiny budget: trials complete, the report
and the best entry are written, and a rerun resumes the study instead of starting again."""

import csv

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("optuna")
yaml = pytest.importorskip("yaml")

from baselines import search, train  # noqa: E402
from baselines.agents import load_hyperparams  # noqa: E402


def test_a_tiny_search_completes_reports_and_resumes(tmp_path, monkeypatch):
    monkeypatch.setenv("SURF_ENV_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "search"
    tiny = ["--algo", "sac", "--env", "surf_env/Surf2D-v0", "--trial-steps", "128", "--eval-every", "100000"]
    tiny += ["--episode-time", "0.01", "--targets", "-0.3", "--eval-starts", "1", "--threads", "1"]
    tiny += ["--out", str(out)]
    calls = []
    real = train.main
    monkeypatch.setattr(train, "main", lambda argv: calls.append(argv) or real(argv))

    text = search.main(tiny + ["--trials", "2"])
    assert len(calls) == 2 and "2 trials complete" in text
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert [r["state"] for r in rows] == ["COMPLETE", "COMPLETE"]
    held = sorted(float(r["held_4_2"]) for r in rows)
    assert all(h > 0 for h in held) and f"{held[0]:.4f}" in text.split("\n")[6]  # best first
    # the best entry is a hyperparameter file train reads, with the searched keys in it
    best = load_hyperparams("sac", "surf_env/Surf2D-v0", out / "best.yml")
    assert best["control_interval"] in (10, 20, 40) and best["frame_stack"] in (1, 4, 8)
    assert best["policy_kwargs"]["net_arch"] in (search.NET_ARCHS["small"], search.NET_ARCHS["medium"])
    assert best["n_envs"] == load_hyperparams("sac", "surf_env/Surf2D-v0")["n_envs"]  # from the base entry
    first = next(r for r in rows if float(r["held_4_2"]) == held[0])
    trial_file = yaml.safe_load((out / f"trial_{first['trial']}" / "hyperparams.yml").read_text())
    assert trial_file["surf_env/Surf2D-v0"] == best

    # resumed: the study has its two trials, so reaching 2 runs none and reaching 3 runs one
    search.main(tiny + ["--trials", "2"])
    assert len(calls) == 2
    text = search.main(tiny + ["--trials", "3"])
    assert len(calls) == 3 and "3 trials complete" in text
    # the resumed run drew a new setting, not the first run's first draw again
    rows = list(csv.DictReader(open(out / "trials.csv")))
    keys = ["batch_size", "control_interval", "frame_stack", "gamma", "learning_rate", "net_arch", "tau"]
    by_trial = {int(r["trial"]): tuple(r[k] for k in keys) for r in rows}
    assert by_trial[2] != by_trial[0], (keys, by_trial)
    # another search in the same folder is refused
    with pytest.raises(SystemExit):
        search.main([a if a != "sac" else "tqc" for a in tiny] + ["--trials", "3"])
