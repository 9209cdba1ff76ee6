"""The surf-sim command line, driven as a user would: run, check, show, errors."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "surf-sim"


def surf_sim(*args, check=True):
    if not BIN.exists():
        pytest.fail(f"{BIN} is missing: run `cargo build --release` first")
    return subprocess.run([str(BIN), *args], capture_output=True, text=True, check=check, cwd=ROOT)


def test_run_writes_diagnostics_and_frames(tmp_path):
    out = tmp_path / "run"
    res = surf_sim(
        "run",
        "surf_flow_2d",
        "--end",
        "0.05",
        "--every",
        "0.01",
        "--frames",
        "1",
        "--out",
        str(out),
        "--quiet",
    )
    assert "surf_flow_2d: t = 0.0500 s in 100 steps" in res.stdout
    rows = list(csv.DictReader(open(out / "diagnostics.csv")))
    assert len(rows) == 6  # t = 0 and every 0.01 s
    assert float(rows[-1]["time"]) == pytest.approx(0.05)
    assert int(rows[-1]["inflow_to_fluid"]) > 0
    frames = sorted(os.listdir(out))
    assert "frames.pvd" in frames and "frame_00005.vtu" in frames
    text = (out / "frame_00005.vtu").read_text()
    assert 'Name="velocity"' in text and 'Name="pressure"' in text and 'Name="kind"' in text


def test_overrides_change_the_scene(tmp_path):
    res = surf_sim("check", "dam_break_2d", "--set", "fluid.spacing=0.008", "--set", "fluid.h=0.0104")
    assert "fluid 300" in res.stdout  # floor(0.1 / 0.008) x (0.2 / 0.008) = 12 x 25


def test_bad_input_is_a_clear_error_not_a_panic():
    res = surf_sim("check", "dam_break_2d", "--set", "fluid.h=-1", check=False)
    assert res.returncode == 1
    assert "fluid.h" in res.stderr and "> 0" in res.stderr
    assert "panicked" not in res.stderr
    res = surf_sim("run", "nope", check=False)
    assert res.returncode == 1 and "built-in scenes are" in res.stderr
    res = surf_sim("run", "dam_break_2d", "--end", "nan", check=False)
    assert res.returncode == 1 and "--end" in res.stderr


def test_blow_up_stops_the_run_with_the_step(tmp_path):
    res = surf_sim(
        "run",
        "hydrostatic_2d",
        "--quiet",
        "--out",
        str(tmp_path),
        "--set",
        "time.dt=3e-3",
        "--set",
        "time.allow_dt_above_cfl=true",
        "--set",
        "time.gravity_ramp=0.0",
        check=False,
    )
    assert res.returncode == 1
    assert "numerical blow-up at step" in res.stderr


def test_show_prints_a_scene_that_check_accepts(tmp_path):
    text = surf_sim("show", "surf_flow_3d").stdout
    assert "allow_dt_above_cfl = true" in text
    path = tmp_path / "scene.toml"
    path.write_text(text)
    assert "36000" in surf_sim("check", str(path)).stdout


def test_show_names_the_board_scenes_profile_and_profile_paper_switches_it():
    import tomllib

    def numerics(*args):
        n = tomllib.loads(surf_sim("show", "surf_board_2d", *args).stdout)["numerics"]
        return n["profile"], n["kernel"], n["artificial_viscosity"]

    assert numerics() == ("robust", "wendland_c2", 0.0)
    assert numerics("--profile", "paper") == ("paper", "cubic_spline", 0.03)
    # --set goes over the profile
    bare = surf_sim("show", "surf_board_2d", "--profile", "paper", "--set", "numerics.artificial_viscosity=0")
    assert tomllib.loads(bare.stdout)["numerics"]["artificial_viscosity"] == 0.0
    bad = surf_sim("baseline", "--profile", "fast", check=False)
    assert bad.returncode != 0 and "--profile" in bad.stderr and "paper" in bad.stderr


def test_ode_model_reproduces_figure8_trend(tmp_path):
    # Figure 8: the larger the controller's mu, the farther the stable position from Z~ = -0.5.
    res = surf_sim("ode-model", "--out", str(tmp_path))
    rows = [line.split() for line in res.stdout.splitlines()[2:8]]
    stationary = [float(r[3]) for r in rows]
    assert all(abs(z + 0.5) < abs(z2 + 0.5) for z, z2 in zip(stationary, stationary[1:], strict=False))
    assert len(list(tmp_path.glob("mu_*.csv"))) == 6
    res = surf_sim("ode-model", "--start", "1,2", check=False)
    assert res.returncode == 1 and "--start" in res.stderr


def test_a_closed_pipe_ends_the_output_quietly():
    # `surf-sim scenes | head -1`: no panic message, as a Unix tool behaves.
    if not BIN.exists():
        pytest.fail(f"{BIN} is missing: run `cargo build --release` first")
    p = subprocess.Popen([str(BIN), "scenes"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    p.stdout.readline()
    p.stdout.close()  # the reader goes away after one line
    err = p.stderr.read().decode()
    p.wait(timeout=30)
    assert "panicked" not in err and "Broken pipe" not in err, err


def test_front_case_measures_the_drop_and_refuses_bad_factors():
    import tomllib

    res = surf_sim("--threads", "1", "front-case", "elliptical_drop_2d", "--dx-factor", "2")
    row = tomllib.loads(res.stdout)
    assert row["problem"] == "elliptical_drop_2d" and row["dx"] == pytest.approx(0.05)
    assert row["stopped"] == "" and row["cpu_seconds"] > 0
    # R/20 at t = 0.0076 s: the semi-axes within 1 % of the exact solution (0.67 % measured)
    assert 0 < row["metrics"]["semi_axis"] < 0.01
    bad = surf_sim("front-case", "dam_break_2d", "--dx-factor", "0", check=False)
    assert bad.returncode != 0 and "--dx-factor" in bad.stderr and "(0, 8]" in bad.stderr
    bad = surf_sim("front-case", "dam_break_2d", "--h-over-dx", "9", check=False)
    assert bad.returncode != 0 and "--h-over-dx" in bad.stderr


def test_the_front_sweep_resumes_and_reports(tmp_path):
    # the running interpreter, so that a venv need not be activated for its packages (matplotlib)
    cmd = [
        sys.executable,
        str(ROOT / "benchmarks" / "front.py"),
        "--out",
        str(tmp_path),
        "--problems",
        "elliptical_drop_2d",
        "--variants",
        "paper,adaptive",
        "--dx",
        "2",
        "--dt",
        "1",
    ]
    env = {**os.environ, "SURF_SIM": str(BIN)}
    first = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    assert first.returncode == 0, first.stderr
    assert "2 cases, 0 already" in first.stderr
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    assert "2 cases, 2 already" in again.stderr
    report = (tmp_path / "front.md").read_text()
    assert "## elliptical_drop_2d" in report and "| paper | 2 | 1 |" in report
    assert "| adaptive | 2 | 4 |" in report
    assert (tmp_path / "front.png").stat().st_size > 10_000
