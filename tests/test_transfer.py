"""The transfer matrix (baselines.transfer): every policy on every scene beside the law and no
control, resumable, the cells rliable's statistics of the folders' episodes."""

import csv
import json

import numpy as np
import pytest

from baselines import transfer

pytest.importorskip("rliable")

# Two short scenes: the stable 2D board and the sheet wave, 0.02 s of control each.
SCENES = ["surf_env/Surf2DStable-v0", "sheet_wave_2d=-0.3"]
ARGS = ["--targets", "-0.3", "-0.4", "--episode-time", "0.02", "--threads", "1"]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache_transfer"))


def run(out, cache, *extra):
    argv = ["--source", "nudged=nudge,random", *extra, "--cache-dir", cache, "--out", str(out)]
    for s in SCENES:
        argv += ["--scene", s]
    return transfer.main(argv + ARGS)


def held_errors(folder):
    with open(folder / "episodes.csv", newline="") as f:
        return [float(r["error_held"]) for r in csv.DictReader(f)]


def test_the_matrix_holds_every_row_on_every_scene_and_resumes(tmp_path, cache, monkeypatch):
    out = tmp_path / "transfer"
    result = run(out, cache)
    assert result["scenes"] == ["surf_board_2d_stable", "sheet_wave_2d"]
    assert result["rows"] == ["paper's law", "no control", "nudged"]
    # per scene its own targets; the source's two policies are its two seeds
    stable, sheet = (result["cells"]["nudged"][s] for s in result["scenes"])
    assert (stable["runs"], stable["seeds"], stable["targets"]) == (4, 2, [-0.4, -0.3])
    assert (sheet["runs"], sheet["seeds"], sheet["targets"]) == (2, 2, [-0.3])
    law = result["cells"]["paper's law"]["surf_board_2d_stable"]
    assert law["ratio_to_law"] == pytest.approx(1.0) and "improvement" not in law
    assert (law["runs_per_target"], stable["runs_per_target"]) == (1, 2)
    # a cell's mean is the mean of its folders' held errors, its ratio the IQMs' ratio
    errors = held_errors(out / "surf_board_2d_stable" / "nudged_s0") + held_errors(
        out / "surf_board_2d_stable" / "nudged_s1"
    )
    assert stable["mean"] == pytest.approx(np.mean(errors), rel=1e-12)
    assert stable["ratio_to_law"] == pytest.approx(stable["iqm"] / law["iqm"], rel=1e-12)
    # each seed's held (4.2) is its mean over the targets (one run per target here; the CSV
    # keeps 7 significant digits)
    assert stable["held_4_2_per_seed"] == pytest.approx(
        [np.mean(held_errors(out / "surf_board_2d_stable" / f"nudged_s{k}")) for k in (0, 1)], rel=1e-6
    )
    assert 0.0 <= stable["improvement"]["p"] <= 1.0
    for name in ("transfer.md", "transfer.json", "transfer.png"):
        assert (out / name).stat().st_size > 0
    text = (out / "transfer.md").read_text()
    lines = {line.split(" | ")[0]: line for line in text.splitlines() if line.startswith("| ")}
    assert "1 run per target: no interval" in lines["| paper's law"]
    assert "no interval" not in lines["| nudged"] and "P " in lines["| nudged"]

    # the matrix is read back from the cells' cache while their episodes are unchanged
    from baselines import compare

    def no_bootstrap(*a, **kw):
        raise AssertionError("recomputed a cached cell")

    with monkeypatch.context() as m:
        m.setattr(compare, "interval_estimates", no_bootstrap)
        m.setattr(compare, "improvement", no_bootstrap)
        assert transfer.matrix(out)["cells"] == result["cells"]

    # a rerun with the same settings evaluates nothing; a torn folder (no settings) is redone
    calls = []
    real = transfer.run_evaluation
    monkeypatch.setattr(transfer, "run_evaluation", lambda *a: calls.append(a[:2]) or real(*a))
    (out / "sheet_wave_2d" / "none" / "transfer.json").unlink()
    again = run(out, cache)
    assert calls == [("sheet_wave_2d", "none")]
    assert again["cells"]["nudged"] == result["cells"]["nudged"]
    # other settings (another seed) do not reuse a folder
    law_folder = out / "surf_board_2d_stable" / "law"
    settings = json.loads((law_folder / "transfer.json").read_text())
    assert settings["seed"] == 500_000 and transfer.is_done(law_folder, settings)
    assert not transfer.is_done(law_folder, dict(settings, seed=7))
    assert not transfer.is_done(law_folder, dict(settings, targets=[-0.3]))


def test_bad_sources_and_scenes_are_refused_by_name(tmp_path, capsys):
    with pytest.raises(SystemExit):
        transfer.main(["--source", "x=no_such_model.zip", "--scene", "surf_board_2d", "--out", str(tmp_path)])
    assert "--source x" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        transfer.main(["--source", "paper's law=ode", "--scene", "surf_board_2d", "--out", str(tmp_path)])
    assert "taken by a reference row" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        transfer.main(["--scene", "surf_board_2d=a,b", "--out", str(tmp_path)])
    assert "must be numbers" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        transfer.main(["--matrix-only", "--out", str(tmp_path / "empty")])
    assert "no evaluations" in capsys.readouterr().err


def test_an_evaluation_claimed_by_a_live_process_is_left_to_it(tmp_path):
    import os
    import subprocess
    import sys

    folder = tmp_path / "scene" / "row"
    folder.mkdir(parents=True)
    assert not transfer.claimed_elsewhere(folder)  # no claim
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (folder / transfer.RUNNING_FILE).write_text(str(other.pid))
        assert transfer.claimed_elsewhere(folder)
    finally:
        other.kill()
        other.wait()
    assert not transfer.claimed_elsewhere(folder)  # its process is gone: redo it
    (folder / transfer.RUNNING_FILE).write_text(str(os.getpid()))
    assert not transfer.claimed_elsewhere(folder)  # our own claim
    # the sources-only plan leaves out the law and no control
    rows = {r for _, r, _, _ in transfer.plan([("a", ["none"])], [("surf_board_2d", None)], references=False)}
    assert rows == {"a"}
