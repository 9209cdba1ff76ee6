"""baselines: the metric (4.1)/(4.2), the action map, the ODE policy against the env's built-in
controller, the nudging policy, the evaluation, the resumable sweep, a training smoke run, and
the env's info["board"] and human render mode.

Needs `pip install .` first; the 2D scene is relaxed once per module (~10-20 s). The training
smoke test is skipped without stable-baselines3 (`pip install .[train]`).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import surf_env
from baselines import NudgePolicy, OdeLaw, OdePolicy, mean_over_targets, positional_error
from baselines import sweep as sweep_mod
from baselines.action_map import exact_action
from baselines.agents import VECNORMALIZE_FILE
from baselines.evaluate import evaluate, write_outputs
from baselines.nudge_policy import augmented_matrix
from baselines.ode_policy import board_inputs
from baselines.policies import policy_spec
from surf_env import SurfEnv, action_to_ratio, ratio_to_action

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache_baselines"))


# -- the metric ------------------------------------------------------------------------------


def test_positional_error_of_known_trajectories():
    target = -0.3
    # alternating +-0.05 around Z~ plus one exact hit: (0 + 4 x 0.05) / 5
    assert positional_error([-0.3, -0.25, -0.35, -0.25, -0.35], target) == pytest.approx(0.04, abs=1e-15)
    # a linear ramp from Z~ to Z~ + 1 over 1001 samples: mean |error| = 0.5
    ramp = target + np.arange(1001) / 1000.0
    assert positional_error(ramp, target) == pytest.approx(0.5, abs=1e-12)
    # Z = Z~ + 0.1 sin(2 pi t) over whole periods: 0.1 x 2/pi
    t = np.arange(100_000) / 100_000
    assert positional_error(target + 0.1 * np.sin(2 * np.pi * t), target) == pytest.approx(
        0.2 / np.pi, rel=1e-9
    )
    assert mean_over_targets([0.1, 0.2, 0.3, 0.4, 0.5]) == pytest.approx(0.3, abs=1e-15)
    with pytest.raises(ValueError, match="non-empty"):
        positional_error([], target)
    with pytest.raises(ValueError, match="finite"):
        positional_error([np.nan], target)
    with pytest.raises(ValueError, match="at least one"):
        mean_over_targets([])


def test_positional_error_with_the_exit_error_held():
    from baselines.metrics import positional_error_held

    # a run of 4 samples that stops after 2 (errors 0 and 0.1): (0 + 0.1 + 2 x 0.1) / 4
    assert positional_error_held([-0.3, -0.2], -0.3, 4) == pytest.approx(0.075, abs=1e-15)
    # a full-length run is plain (4.1)
    assert positional_error_held([-0.3, -0.25, -0.35], -0.3, 3) == pytest.approx(0.1 / 3, abs=1e-15)
    with pytest.raises(ValueError, match="at least the trace length"):
        positional_error_held([-0.3, -0.2, -0.1], -0.3, 2)


def test_capsizes_and_blow_ups_are_charged_the_worst_error():
    from baselines.metrics import charged_error, held_from_run, positional_error_held, worst_error

    worst = worst_error(-0.8, 0.8, -0.3)
    assert worst == pytest.approx(1.1)
    assert charged_error("left_domain", -0.25, worst) == 0.25
    assert charged_error("capsized", 0.01, worst) == charged_error("blow_up", 0.0, worst) == worst
    # 2 samples of 4 run (errors 0 and 0.1), the other 2 charged 1.1
    held = positional_error_held([-0.3, -0.2], -0.3, 4, charge=worst)
    assert held == pytest.approx((0.1 + 2 * 1.1) / 4, abs=1e-15)
    assert held_from_run(0.05, 2, 4, worst) == pytest.approx(held, abs=1e-15)


# -- the action map and the laws -------------------------------------------------------------


def test_exact_action_is_nearest_reachable_t():
    t_range = (-1.0, 2.0)
    ts = 0.5 + 1.4 * np.sin(np.arange(5000.0))  # not lo + (hi - lo) U: that lands on the grid
    ours = np.array([action_to_ratio(np.array([exact_action(t, t_range)]), t_range)[0] for t in ts]) - ts
    plain = np.array([action_to_ratio(np.array([ratio_to_action(t, t_range)]), t_range)[0] for t in ts]) - ts
    assert np.all(np.abs(ours) <= np.abs(plain))
    assert np.all(np.abs(ours) <= np.spacing(ts - t_range[0]))  # the bound of baselines/action_map.py
    assert np.mean(ours == 0.0) > np.mean(plain == 0.0)
    assert (
        exact_action(0.5, t_range) == 0.0
        and exact_action(-7.0, t_range) == -1.0
        and exact_action(9, t_range) == 1.0
    )


def test_the_action_map_is_rusts_and_keeps_the_bits_of_the_numpy_map():
    # The map the envs applied when it was written in numpy, evaluated in the same order: the
    # Rust map must give the same bits (rollouts stay bitwise the same).
    rng = np.random.default_rng(0)
    a = np.concatenate([rng.uniform(-1.5, 1.5, 20_000), [-1.0, 1.0, 0.0, -0.0, 1e-300, -7.0]])
    for lo, hi in [(-1.0, 2.0), (-0.5, 0.5), (-1.5, 1.5), (0.1, 0.3)]:
        want = lo + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (hi - lo)
        got = action_to_ratio(a, (lo, hi), batch=len(a))
        assert got.tobytes() == want.tobytes(), (lo, hi)
        back = 2.0 * (want - lo) / (hi - lo) - 1.0
        assert ratio_to_action(want, (lo, hi)).tobytes() == back.tobytes()
    with pytest.raises(ValueError, match="env 2: control: action must be finite"):
        action_to_ratio(np.array([0.0, 0.5, np.nan]), (-1.0, 2.0), batch=3)
    with pytest.raises(ValueError, match="t_range must be finite with low < high"):
        action_to_ratio(np.zeros(1), (1.0, 1.0))


def test_ode_law_gains_and_hand_values():
    for mu in (1.0, 2.0, 5.0, 10.0, 20.0, 50.0):
        a, b, c = OdeLaw(mu=mu).gains
        assert (
            a == pytest.approx(60 / mu, rel=1e-14) and b == pytest.approx(47 / mu, rel=1e-14) and c == -12.0
        )
    law = OdeLaw()  # mu 5: a = 12, b = 9.4, c = -12 (src/control/ode_controller.rs, euler_step_of_2_7)
    assert law.theta_dot(-0.4, 0.1, -0.05, -0.5, -0.07) == pytest.approx(1.9, abs=1e-14)
    assert law.ratio(-0.06, -0.07) == pytest.approx(0.4, abs=1e-15)  # foot_forces.rs hand values
    assert law.ratio(-0.06, -0.02) == pytest.approx(0.6, abs=1e-15)  # theta clipped to theta_m
    with pytest.raises(ValueError, match="mu must be != 0"):
        OdeLaw(mu=0.0)
    with pytest.raises(ValueError, match="pole"):
        OdeLaw(poles=(-3.0, 0.0, -5.0))
    with pytest.raises(ValueError, match="dt"):
        OdePolicy(OdeLaw(), dt=0.0)


def test_nudge_gain_poles_as_documented():
    ev = np.linalg.eigvals(augmented_matrix(OdeLaw(mu=5.0), mu_actual=20.0, k_nudge=0.3))
    real = np.sort(ev[np.abs(ev.imag) < 1e-12].real)
    assert real == pytest.approx([-0.90, -0.46], abs=0.005)
    pair = ev[ev.imag > 1e-12][0]
    assert pair.real == pytest.approx(-5.32, abs=0.005) and pair.imag == pytest.approx(12.03, abs=0.005)
    assert np.all(ev.real < 0)


def test_policy_predict_signature_state_and_nudge():
    scale = np.array([0.8, 2.5, np.pi / 2, np.pi, 0.06])
    ode = OdePolicy(OdeLaw(), dt=1e-3, obs_scale=scale)
    board = {"Z": -0.35, "V": 0.2, "theta_hat": -0.06, "omega": 0.0, "Y": 0.0, "t": 0.0}
    infos = [{"board": board, "target_z": -0.4}, {"board": dict(board, Z=-0.45), "target_z": -0.4}]
    obs = np.zeros((2, 5), np.float32)
    a, state = ode.predict(obs, None, np.array([True, True]), True, infos=infos)
    assert a.shape == (2, 1) and state.shape == (2,) and np.all(state != -0.06)
    # state passed back carries theta; episode_start restarts env 1 from theta_hat
    a2, state2 = ode.predict(obs, state, np.array([False, True]), True, infos=infos)
    assert state2[1] == state[1] and state2[0] != state[0]
    # a single observation gives a single action
    a1, _ = ode.predict(obs[0], None, None, True, infos=infos[0])
    assert a1.shape == (1,)
    # k_nudge = 0 is the ODE policy; a positive gain moves theta~ by dt k (Z - Z~), clipped
    flat = NudgePolicy(OdeLaw(), dt=1e-3, obs_scale=scale, k_nudge=0.0)
    an, sn = flat.predict(obs, None, None, True, infos=infos)
    assert np.array_equal(an, a) and np.array_equal(sn[:, 0], state) and np.all(sn[:, 1] == -0.07)
    nudge = NudgePolicy(OdeLaw(), dt=1e-3, obs_scale=scale, k_nudge=0.3)
    _, sk = nudge.predict(obs, None, None, True, infos=infos)
    assert sk[:, 1] == pytest.approx([-0.07 + 1e-3 * 0.3 * 0.05, -0.07 - 1e-3 * 0.3 * 0.05], abs=1e-15)
    big = NudgePolicy(OdeLaw(), dt=10.0, obs_scale=scale, k_nudge=0.3)
    _, sb = big.predict(obs, None, None, True, infos=infos)
    assert sb[:, 1].tolist() == [-0.05, -0.10]
    with pytest.raises(ValueError, match="theta_tilde_range"):
        NudgePolicy(OdeLaw(theta_tilde=-0.2), dt=1e-3)


# -- the env's info["board"] and render_mode="human" ------------------------------------------


def test_info_board_is_the_float64_state(cache):
    env = SurfEnv(cache_dir=cache, control_interval=5, record_trace=True, episode_time=0.02)
    obs, info = env.reset(seed=3)
    for _ in range(3):
        b = info["board"]
        assert set(b) == {"t", "Z", "V", "theta_hat", "omega", "Y", "exact"}
        assert b["t"] == info["t"] and b["Z"] == pytest.approx(info["Z"], abs=1e-15)
        s = env.obs_scale
        assert b["Z"] - info["target_z"] == pytest.approx(float(obs[0]) * s[0], abs=1e-7)
        assert b["theta_hat"] == pytest.approx(float(obs[2]) * s[2], abs=1e-7)
        assert b["V"] == pytest.approx(float(obs[1]) * s[1], rel=1e-6, abs=1e-9)
        obs, _, _, _, info = env.step(np.array([0.2], np.float32))
        assert info["board"]["Z"] == info["Z_trace"][-1]


def test_render_human_headless(cache):
    code = (
        "import numpy as np, surf_env\n"
        f"e = surf_env.SurfEnv(render_mode='human', cache_dir={cache!r}, episode_time=0.01)\n"
        "e.reset(seed=0)\n"
        "e.step(np.zeros(1, np.float32))\n"
        "assert e.render() is None\n"
        "shown = e._window.image\n"
        "e2 = surf_env.SurfEnv(render_mode='rgb_array', cache_dir=" + repr(cache) + ", episode_time=0.01)\n"
        "e2.reset(seed=0); e2.step(np.zeros(1, np.float32))\n"
        "assert np.array_equal(shown, e2.render())\n"
        "e.close()\n"
        "print('ok')\n"
    )
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


# -- the reference policy against the built-in controller -------------------------------------


def _paired_run(cache, policy_for, steps, target=-0.4):
    # The stabilised scene (dt = 1.8e-4): 500 steps are 0.09 s, before the flow has amplified
    # the action map's one-ulp residual (on surf_board_2d, 500 steps = 0.25 s reach 3e-12).
    kw = dict(
        scene="surf_board_2d_stable",
        cache_dir=cache,
        control_interval=1,
        start_jitter_steps=0,
        record_trace=True,
    )
    builtin, ext = SurfEnv(controller="ode", **kw), SurfEnv(**kw)
    policy = policy_for(ext)
    builtin.reset(seed=0, options={"target_z": target})
    obs, info = ext.reset(seed=0, options={"target_z": target})
    state, dt_max, dz_max = None, 0.0, 0.0
    for k in range(steps):
        action, state = policy.predict(obs, state, np.array([k == 0]), True, infos=info)
        _, _, term_b, _, info_b = builtin.step(np.zeros(1))
        obs, _, term_e, _, info = ext.step(action)
        assert not (term_b or term_e)
        dt_max = max(dt_max, abs(info_b["T"] - info["T"]))
        dz_max = max(dz_max, abs(info_b["Z_trace"][-1] - info["Z_trace"][-1]))
    return dt_max, dz_max, info["board"]["exact"]


@pytest.mark.skipif(
    not hasattr(surf_env._core.Env, "board_state"),
    reason="needs the native Env.board_state() (src/python/env.rs): info['board'] is not exact yet",
)
def test_ode_policy_is_the_builtin_controller_with_exact_state(cache):
    # Exact inputs leave only the action map's residual (<= one ulp of T - T_lo per step).
    dt_max, dz_max, exact = _paired_run(cache, OdePolicy.for_env, 500)
    assert exact and dt_max < 1e-14 and dz_max < 1e-15


def test_the_policy_is_the_builtin_law_bitwise_over_an_episode(cache):
    """Fed the built-in controller's own board state, the policy forms the built-in T to the
    bit at every SPH step of an episode: both are the one Rust law (``_core.OdeLaw`` steps the
    board's ``TSource::Ode``). A law re-implemented in Python would have to match every
    operation's rounding; this test holds it to that."""
    assert OdeLaw is surf_env._core.OdeLaw
    kw = dict(scene="surf_board_2d_stable", cache_dir=cache, control_interval=1, start_jitter_steps=0)
    builtin = SurfEnv(controller="ode", episode_time=0.05, **kw)
    for policy in (OdePolicy.for_env(builtin), NudgePolicy.for_env(builtin, k_nudge=0.0)):
        obs, info = builtin.reset(seed=0, options={"target_z": -0.4})
        state, steps, done = None, 0, False
        while not done:
            x = board_inputs(obs, info, policy.obs_scale)
            state = policy._initial_state(x) if state is None else state
            ratios, state = policy._step(x, state)
            obs, _, term, trunc, info = builtin.step(np.zeros(1))
            assert ratios[0] == info["T"] and not term, (steps, ratios[0], info["T"])
            steps, done = steps + 1, trunc
        assert steps == round(0.05 / builtin.facts.dt)


def test_ode_policy_reproduces_the_builtin_controller(cache):
    """At the paper's rate from the release, the policy's T matches the Rust controller's to
    round-off over 500 SPH steps (0.09 s) of its own env. The residual comes from the action
    map (one ulp of T - T_lo per step); the SPH flow amplifies it (1e-11 after 1000 steps)."""
    dt_max, dz_max, _ = _paired_run(cache, OdePolicy.for_env, 500)
    assert dt_max < 1e-12 and dz_max < 1e-14, (dt_max, dz_max)
    # the same comparison sees a law that is not the scene's: sigma 9 instead of 10
    dt_bad, _, _ = _paired_run(cache, lambda env: OdePolicy.for_env(env, sigma=9.0), 5)
    assert dt_bad > 1e-3


# -- evaluation, sweep, training -------------------------------------------------------------


def test_the_training_bar_follows_the_budget_that_ends_first():
    from baselines.train import budget_fraction

    # --minutes 1 with the default --steps 1,000,000: the time budget ends first
    assert budget_fraction(10_000, 1_000_000, 30.0, 60.0) == 0.5
    assert budget_fraction(20_000, 1_000_000, 60.0, 60.0) == 1.0
    # a step budget that ends first
    assert budget_fraction(900, 1_000, 1.0, 60.0) == 0.9
    assert budget_fraction(5_000, 1_000, 120.0, 60.0) == 1.0


def test_evaluate_matches_the_env_reward(cache, tmp_path):
    """(4.1) from the trace equals what the rewards say: at one SPH step per action the return
    is -sum_{m >= 1} |Z_m - Z~|, and (4.1) adds |Z_0 - Z~| and divides by the sample count."""
    spec = policy_spec("none")
    runs, summary = evaluate(
        spec, targets=[-0.3, -0.2], episode_time=0.01, control_interval=1, cache_dir=cache, progress=False
    )
    env = SurfEnv(cache_dir=cache, control_interval=1, start_jitter_steps=0, episode_time=0.01)
    for e in runs:
        _, info = env.reset(seed=e.seed, options={"target_z": e.target_z, "warmup_steps": 0})
        total, n, done = 0.0, 0, False
        while not done:
            _, r, term, trunc, _ = env.step(np.zeros(1))
            total, n, done = total + r, n + 1, term or trunc
        expect = (abs(info["Z"] - e.target_z) - total) / (n + 1)
        assert e.error == pytest.approx(expect, rel=1e-12)
    assert summary["eps_bar"] == pytest.approx(np.mean([e.error for e in runs]), rel=1e-15)
    write_outputs(runs, summary, tmp_path / "none")
    for name in ("episodes.csv", "summary.json", "results.md", "z_of_t.png"):
        assert (tmp_path / "none" / name).stat().st_size > 0


def test_evaluate_replicas_over_warmups(cache, tmp_path):
    """Several warm-ups give one episode per target each, from different starts, and the
    replicas' (4.2) and their spread (here for the ODE controller with a constant offset)."""
    spec = policy_spec("ode-offset", offset=-0.3)
    runs, summary = evaluate(
        spec, targets=[-0.6, -0.5], episode_time=0.01, warmup_steps=[0, 15], cache_dir=cache
    )
    assert [e.target_z for e in runs] == [-0.6, -0.5, -0.6, -0.5]  # both on one side of the board
    assert runs[0].z[0] != runs[2].z[0]  # the warm-up moved the start
    reps = summary["eps_bar_held_replicas"]
    assert len(reps) == 2 and reps[0] != reps[1]
    assert reps[0] == pytest.approx(np.mean([runs[0].error_held, runs[1].error_held]), rel=1e-15)
    assert summary["eps_bar_held_std"] == pytest.approx(np.std(reps, ddof=1), rel=1e-12)
    assert summary["warmup_steps"] == [0, 15] and summary["law"]["offset"] == -0.3
    assert summary["controller"] == "ode_residual" and summary["law"]["mu"] == 5.0
    write_outputs(runs, summary, tmp_path / "rep")
    assert "per replica" in (tmp_path / "rep" / "results.md").read_text()


def test_sweep_resumes_without_recomputing(cache, tmp_path, monkeypatch):
    out = tmp_path / "sweep"
    grid = dict(
        scene="surf_board_2d_stable",
        mus=(5.0, 10.0),
        thetas=(-0.07,),
        targets=(-0.3,),
        episode_time=0.005,
        workers=2,
        cache_dir=cache,
        progress=False,
    )
    runs = sweep_mod.sweep(out, **grid)
    assert len(runs) == 2 and len((out / "runs.jsonl").read_text().splitlines()) == 2
    calls = []
    real = sweep_mod.run_one
    monkeypatch.setattr(sweep_mod, "run_one", lambda *a, **kw: calls.append(a) or real(*a, **kw))
    with open(out / "runs.jsonl", "a") as f:
        f.write('{"mu": 20.0, "theta_ti')  # a run torn by a kill is ignored and redone
    again = sweep_mod.sweep(out, **dict(grid, mus=(5.0, 10.0, 20.0)))
    assert [c[1] for c in calls] == [20.0]
    assert {k: again[k] for k in runs} == runs and len(again) == 3
    text = sweep_mod.render_tables(again, "surf_board_2d_stable", (5.0, 10.0, 20.0), (-0.07,), (-0.3,))
    assert "4.62e-02" in text and f"{runs[sweep_mod.run_key(5.0, -0.07, -0.3)]['error_4_1']:.2e}" in text
    row = runs[sweep_mod.run_key(5.0, -0.07, -0.3)]
    assert row["error_held"] >= 0 and f"{row['error_held']:.2e}" in text.split("early end charged")[1]
    with pytest.raises(ValueError, match="another --out"):
        sweep_mod.sweep(out, **dict(grid, episode_time=0.01))


@pytest.mark.parametrize("controller", ["external", "ode_residual"])
def test_training_smoke_run_saves_a_model_that_evaluates(cache, tmp_path, monkeypatch, controller):
    pytest.importorskip("stable_baselines3")
    from baselines import train

    monkeypatch.setenv("SURF_ENV_CACHE_DIR", cache)
    out = tmp_path / "ppo"
    run = train.main(
        [
            "--algo",
            "ppo",
            "--controller",
            controller,
            "--steps",
            "2048",
            "--num-envs",
            "2",
            "--control-interval",
            "5",
            "--episode-time",
            "0.02",
            "--eval-every",
            "1024",
            "--eval-episodes",
            "1",
            "--checkpoint-every",
            "1024",
            "--threads",
            "1",
            "--out",
            str(out),
        ]
    )
    assert run["steps_trained"] >= 2048 and run["seed"] == 0
    saved = json.loads((out / "run.json").read_text())
    assert saved["control_interval"] == 5 and saved["algo"] == "ppo" and saved["controller"] == controller
    assert saved["t_range"] == list(surf_env._common.DEFAULT_T_RANGE[controller])
    assert (out / "progress.csv").stat().st_size > 0 and list((out / "checkpoints").glob("*.zip"))
    assert (out / "evaluations.npz").exists() and (out / "best" / "best_model.zip").exists()
    # the best model's normalisation is the one its evaluation ran with, saved beside it
    assert saved["normalize"] and (out / "best" / VECNORMALIZE_FILE).exists()
    spec = policy_spec(str(out / "model.zip"))
    assert spec.control_interval == 5 and spec.controller == controller
    if controller == "ode_residual":  # continue it: steps add up, the parent's wall time too
        more = train.main(
            ["--algo", "ppo", "--controller", controller, "--steps", "512", "--num-envs", "2"]
            + ["--control-interval", "5", "--episode-time", "0.02", "--eval-every", "100000"]
            + ["--threads", "1", "--init-from", str(out / "model.zip"), "--out", str(tmp_path / "more")]
        )
        assert more["steps_trained"] >= run["steps_trained"] + 512 and more["steps_this_run"] >= 512
        assert more["wall_seconds_total"] >= run["wall_seconds"]
    runs, summary = evaluate(spec, targets=[-0.3], episode_time=0.01, cache_dir=cache, progress=False)
    steps = round(0.01 / SurfEnv(cache_dir=cache).facts.dt)
    assert (
        np.isfinite(summary["eps_bar"]) and len(runs[0].z) == steps + 1 and runs[0].actions == -(-steps // 5)
    )


def test_the_evaluation_pipeline_is_the_training_wrappers(cache, tmp_path):
    # A policy trained behind VecFrameStack + VecNormalize sees at evaluation, through
    # ObservationPipeline, bitwise the observations those wrappers would give it.
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv

    from baselines.agents import ObservationPipeline, wrap_training_env

    kw = dict(scene="surf_board_2d", cache_dir=cache, episode_time=0.03, control_interval=5)
    venv, norm = wrap_training_env(DummyVecEnv([lambda: SurfEnv(**kw)]), normalize=True, frame_stack=3)
    venv.seed(4)
    venv.reset()
    for _ in range(8):  # statistics that are not the identity
        venv.step(np.array([[0.3]], np.float32))
    norm.training = False
    norm.save(str(tmp_path / VECNORMALIZE_FILE))
    pipeline = ObservationPipeline.for_model(tmp_path / "model.zip", {"normalize": True, "frame_stack": 3})
    raw = SurfEnv(**kw)
    venv.seed(9)
    wrapped = venv.reset()
    obs, _ = raw.reset(seed=9)
    assert pipeline(obs, True).tobytes() == wrapped[0].tobytes()
    for k in range(5):
        a = np.array([0.1 * k], np.float32)
        wrapped, _, done, _ = venv.step(a[None])
        obs, _, term, trunc, _ = raw.step(a)
        assert not (term or trunc or done[0])
        assert pipeline(obs, False).tobytes() == wrapped[0].tobytes()


def test_evaluate_command_records_its_arguments_and_the_pose_kick(cache, tmp_path):
    from baselines.evaluate import main as evaluate_main

    argv = ["--policy", "none", "--targets", "-0.4", "--episodes", "2", "--episode-time", "0.02"]
    argv += ["--start-offset", "0.02", "--start-pitch", "0.03", "--cache-dir", cache, "--out", str(tmp_path)]
    summary = evaluate_main(argv)
    stored = json.loads((tmp_path / "none" / "summary.json").read_text())
    assert stored["command"] == "python -m baselines.evaluate " + " ".join(argv)
    assert stored["start_kick"] == {"velocity": 0.0, "pitch_rate": 0.0, "offset": 0.02, "pitch": 0.03}
    # the two replicas start from differently posed boards
    assert summary["eps_bar_held_replicas"][0] != summary["eps_bar_held_replicas"][1]
