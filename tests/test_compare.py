"""baselines.compare: rliable's IQM, probability of improvement and performance profiles over
evaluation folders, on synthetic episodes whose answers are known.

Needs the ``train`` extra (rliable, matplotlib); skipped without it.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from scipy import stats

pytest.importorskip("rliable")

from baselines import compare as cmp  # noqa: E402

TARGETS = (-0.6, -0.5, -0.4, -0.3, -0.2)


def write_eval(folder, errors: np.ndarray) -> str:
    """An evaluation folder whose episodes have held errors `errors` (episodes, targets)."""
    folder.mkdir(parents=True)
    with (folder / "episodes.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["target_z", "seed", "error_4_1", "error_held", "duration_s", "reason"])
        seed = 0
        for k, z in enumerate(TARGETS):
            for e in errors[:, k]:
                w.writerow([z, seed, e, e, 10.0, "time_limit"])
                seed += 1
    return str(folder)


@pytest.fixture
def folders(tmp_path):
    rng = np.random.default_rng(3)
    law = 0.25 + 0.02 * rng.standard_normal((5, 5))
    seeds = [0.05 + 0.01 * rng.standard_normal((5, 5)) + 0.01 * s for s in range(3)]
    seeds[2][0, 0] = 0.9  # one capsized run: the IQM should not follow it, the mean does
    return (
        {
            "law": [write_eval(tmp_path / "law", law)],
            "learned": [write_eval(tmp_path / f"s{s}", m) for s, m in enumerate(seeds)],
        },
        law,
        seeds,
    )


def test_the_score_matrix_stacks_seeds_as_runs_per_target(folders):
    groups, law, seeds = folders
    m = cmp.score_matrix([cmp.Path(f) for f in groups["learned"]])
    assert m.shape == (15, 5)
    np.testing.assert_array_equal(m, np.vstack(seeds))
    np.testing.assert_array_equal(cmp.score_matrix([cmp.Path(groups["law"][0])]), law)


def test_iqm_is_the_interquartile_mean_and_ignores_one_outlier(folders):
    groups, law, seeds = folders
    out = cmp.compare({k: [cmp.Path(f) for f in v] for k, v in groups.items()}, "law", reps=200)
    learned = out["policies"]["learned"]
    every = np.vstack(seeds).ravel()
    assert learned["iqm"] == pytest.approx(stats.trim_mean(every, 0.25), rel=1e-12)
    assert learned["mean"] == pytest.approx(every.mean(), rel=1e-12)
    assert learned["iqm"] < 0.07 < learned["mean"] + 0.01  # the 0.9 run moves the mean only
    assert learned["iqm_ci"][0] <= learned["iqm"] <= learned["iqm_ci"][1]
    assert out["policies"]["law"]["iqm_ratio"] == 1.0
    assert learned["iqm_ratio"] == pytest.approx(learned["iqm"] / out["policies"]["law"]["iqm"])
    # every seed has its own row, paired with the law's starts
    assert {"learned: s0", "learned: s1", "learned: s2"} <= set(out["policies"])


def test_probability_of_improvement_is_one_when_every_run_holds_closer(folders):
    groups, law, seeds = folders
    paths = {k: [cmp.Path(f) for f in v] for k, v in groups.items()}
    out = cmp.compare(paths, "law", reps=200)
    # seed 0 and 1 hold closer than the law on every run
    assert out["policies"]["learned: s0"]["improvement"] == {"p": 1.0, "ci": [1.0, 1.0]}
    # seed 2 lost one run of the first target out of 25 pairs with the law's 5 there
    p = out["policies"]["learned: s2"]["improvement"]["p"]
    assert p == pytest.approx(1.0 - (5 / 25) / 5)
    worse = cmp.compare({"learned": paths["learned"][:1], "law": paths["law"]}, "learned", reps=200)
    assert worse["policies"]["law"]["improvement"]["p"] == 0.0


def test_mismatched_evaluations_are_refused_by_folder(tmp_path, folders):
    groups, law, _ = folders
    short = write_eval(tmp_path / "short", law[:3])
    wrong = tmp_path / "wrong"
    wrong.mkdir()
    (wrong / "episodes.csv").write_text("target_z,error_held\n-0.6,0.1\n-0.5,0.1\n-0.5,0.2\n")
    with pytest.raises(ValueError, match="do not pair"):
        cmp.compare({"law": [cmp.Path(groups["law"][0])], "short": [cmp.Path(short)]}, "law", reps=100)
    with pytest.raises(ValueError, match="wrong.*targets"):
        cmp.score_matrix([cmp.Path(groups["law"][0]), wrong])
    with pytest.raises(FileNotFoundError, match="episodes.csv"):
        cmp.score_matrix([tmp_path])
    with pytest.raises(ValueError, match="reference 'nobody'"):
        cmp.compare({"law": [cmp.Path(groups["law"][0])]}, "nobody")


def test_the_command_writes_table_json_and_profile(tmp_path, folders):
    groups, _, _ = folders
    episodes = cmp.Path(groups["law"][0]) / "episodes.csv"
    episodes.write_text(episodes.read_text().replace("time_limit", "left_domain", 1))
    out = tmp_path / "cmp"
    cmp.main(
        [
            "--reference",
            "law=" + groups["law"][0],
            "--policy",
            "learned=" + ",".join(groups["learned"]),
            "--reps",
            "100",
            "--out",
            str(out),
        ]
    )
    table = (out / "compare.md").read_text()
    assert "| learned | 15 x 5 |" in table and "| law | 5 x 5 |" in table
    # every synthetic run reached the time limit but the one of the law's made to leave early
    rows = {line.split(" | ")[0]: line for line in table.splitlines() if line.startswith("| ")}
    assert rows["| law"].endswith("| 24/25 |") and rows["| learned"].endswith("| 75/75 |")
    result = json.loads((out / "compare.json").read_text())
    assert result["reference"] == "law" and result["reps"] == 100
    assert (out / "profile.png").stat().st_size > 10_000
    with pytest.raises(SystemExit):
        cmp.main(["--reference", "law", "--out", str(out)])  # no =FOLDER


def test_start_sets_of_one_seed_pool_and_unpaired_folders_get_no_p(tmp_path):
    # Three start sets, each with one run per target: the law pooled over them (3 runs), a
    # seed's folders of the same name under different sets kept apart, and a single folder
    # (1 run) not paired with the 3-run law.
    rng = np.random.default_rng(5)
    groups: dict[str, list] = {"law": [], "s0": []}
    for k in range(3):
        groups["law"].append(
            cmp.Path(write_eval(tmp_path / f"set{k}" / "law", 0.3 + 0.01 * rng.random((1, 5))))
        )
        groups["s0"].append(
            cmp.Path(write_eval(tmp_path / f"set{k}" / "s0", 0.05 + 0.01 * rng.random((1, 5))))
        )
    result = cmp.compare(groups, "law", reps=100)
    rows = result["policies"]
    assert rows["s0"]["runs_per_task"] == 3 and rows["s0"]["improvement"]["p"] == 1.0
    singles = [name for name in rows if name.startswith("s0: ")]
    assert len(singles) == 3 and all("set" in name for name in singles)
    assert all("improvement" not in rows[name] for name in singles)
