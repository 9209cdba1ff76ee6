"""What surf-sim's report commands leave behind: the baseline's output folder holds one run,
and validate ends each case with a verdict against its tolerance and fails when one fails."""

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "surf-sim"

# The 2D board scene relaxed for 0.05 s and controlled for 10 steps: seconds, not minutes.
TINY_BASELINE = ("surf_board_2d", "--set", "board.release_time=0.05", "--duration", "0.005", "--quiet")


def surf_sim(*args):
    if not BIN.exists():
        pytest.fail(f"{BIN} is missing: run `cargo build --release` first")
    return subprocess.run([str(BIN), *args], capture_output=True, text=True, cwd=ROOT)


def test_a_second_baseline_run_replaces_the_first_runs_files(tmp_path):
    out, cache = tmp_path / "baseline", tmp_path / "cache"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    common = (*TINY_BASELINE, "--out", str(out), "--cache", str(cache))
    first = surf_sim("baseline", *common, "--targets", "-0.3,-0.2")
    assert first.returncode == 0, first.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "board_-0.20.csv",
        "board_-0.30.csv",
        "notes.txt",
        "results.csv",
        "results.md",
    ]
    second = surf_sim("baseline", *common, "--targets", "-0.3")
    assert second.returncode == 0, second.stderr
    assert "replaced an earlier run's 4 files" in second.stdout
    # One run's files, and the files the run does not own kept.
    assert sorted(p.name for p in out.iterdir()) == [
        "board_-0.30.csv",
        "notes.txt",
        "results.csv",
        "results.md",
    ]
    assert (out / "notes.txt").read_text() == "mine"
    table = (out / "results.md").read_text()
    assert "-0.30" in table and "-0.20" not in table
    rows = (out / "results.csv").read_text().splitlines()
    assert len(rows) == 2  # the header and Z~ = -0.3


def test_a_failed_baseline_run_leaves_the_earlier_run_alone(tmp_path):
    out, cache = tmp_path / "baseline", tmp_path / "cache"
    common = (*TINY_BASELINE, "--out", str(out), "--cache", str(cache))
    assert surf_sim("baseline", *common, "--targets", "-0.3").returncode == 0
    bad = surf_sim("baseline", *common, "--targets", "nan")
    assert bad.returncode == 1 and "--targets" in bad.stderr
    assert sorted(p.name for p in out.iterdir()) == ["board_-0.30.csv", "results.csv", "results.md"]


def test_validate_prints_a_verdict_per_case_and_fails_when_one_fails(tmp_path):
    # hydrostatic_2d at twice its spacing: the interior misses its 5 % (tests/validation_references.rs
    # asserts it at the scene's spacing, where it holds: 3.8 % measured).
    coarse = ("--set", "fluid.spacing=0.02", "--set", "fluid.h=0.026")
    res = surf_sim("validate", "--only", "hydrostatic_2d", *coarse, "--out", str(tmp_path))
    assert res.returncode == 1, res.stdout + res.stderr
    lines = res.stdout.splitlines()
    assert "  verdict: hydrostatic_2d FAIL" in lines
    failed = [line for line in lines if line.startswith("    FAIL dx 0.02: interior max error")]
    assert len(failed) == 1 and failed[0].endswith("(limit < 5 %)")
    held = [line for line in lines if line.startswith("    ok   dx 0.02:")]
    assert len(held) == 1 and held[0].endswith("interior layers (limit >= 5)")
    assert lines[-1] == "validate: 1 cases: 0 PASS, 1 FAIL (hydrostatic_2d), 0 reported only"
