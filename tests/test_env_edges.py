"""The env's edges: argument errors name the argument and its limit, Ctrl-C stops a long call,
envs pickle and copy into independent envs that continue bitwise, the vector env honours
``max_episode_steps`` and reports the same infos as the single env.

Needs `pip install -e .` (or `pip install .` run from outside the tree) first; 2D scene only.
"""

from __future__ import annotations

import copy
import multiprocessing
import os
import pickle
import signal
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest

import surf_env
from surf_env import SurfEnv, SurfVectorEnv

SHORT = dict(episode_time=0.05, control_interval=10, start_jitter_steps=10)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache"))


def a(x: float) -> np.ndarray:
    return np.array([x], np.float32)


# -- argument errors ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(num_threads=1000), ["num_threads", "between 1 and"]),
        (dict(num_threads=10**6), ["num_threads", "between 1 and"]),
        (dict(control_interval=2**40), ["control_interval", "between 1 and 1000000"]),
        (dict(control_interval=0), ["control_interval"]),
        (dict(start_jitter_steps=10**12), ["start_jitter_steps", "between 0 and"]),
        (dict(controller="pid"), ["controller", "external", "ode_residual"]),
        (dict(episode_time=complex(1, 1)), ["episode_time", "real"]),
        (dict(target_z=float("nan")), ["target_z", "finite"]),
    ],
)
def test_constructor_arguments_are_refused_by_name_with_their_limit(cache, kwargs, words):
    with pytest.raises(ValueError) as e:
        SurfEnv(cache_dir=cache, **kwargs)
    for w in words:
        assert w in str(e.value), str(e.value)


def test_num_envs_is_bounded(cache):
    limit = surf_env.LIMITS["num_envs"]
    with pytest.raises(ValueError, match=f"num_envs must be between 1 and {limit}"):
        SurfVectorEnv(20000, cache_dir=cache)
    with pytest.raises(ValueError, match="num_envs"):
        SurfVectorEnv(0, cache_dir=cache)


def test_the_native_layer_checks_its_own_arguments(cache):
    # Past the Python checks, the Rust side names the argument too (no OverflowError).
    with pytest.raises(ValueError, match="`num_threads`: must be an int between 1 and"):
        surf_env._core.Spec("surf_board_2d", cache, num_threads=10**30)
    with pytest.raises(ValueError, match="`controller`: `pid` is not one of"):
        surf_env._core.Spec("surf_board_2d", cache, controller="pid")
    env = surf_env._core.Env(surf_env._core.Spec("surf_board_2d", cache))
    with pytest.raises(ValueError, match="`warmup_steps`: must be an int between 0 and 1000000"):
        env.reset(-0.2, 10**12)


def test_step_and_reset_arguments(cache):
    env = SurfEnv(cache_dir=cache, **SHORT)
    env.reset(seed=0)
    for bad in (None, "x", complex(0.1, 0.2), np.array([1j]), [[0.1, 0.2]]):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    with pytest.raises(ValueError) as e:
        env.step(a(float("nan")))
    assert str(e.value).count("finite") == 1 and "control: control" not in str(e.value)
    with pytest.raises(ValueError, match="option warmup_steps must be between 0 and"):
        env.reset(options={"warmup_steps": 10**12})
    vec = SurfVectorEnv(2, cache_dir=cache, render_mode="rgb_array", **SHORT)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="render_env index must be between 0 and 1"):
        vec.render_env(-1)


# -- Ctrl-C -------------------------------------------------------------------------------------
# The child restores Python's SIGINT handler: a test run started in the background by a
# non-interactive shell (`cmd &`) inherits SIGINT ignored, and Python then installs none.
_CHILD = """
import signal
signal.signal(signal.SIGINT, signal.default_int_handler)
import numpy as np, surf_env
{setup}
print("started", flush=True)
try:
    {call}
    print("finished")
except KeyboardInterrupt as e:
    print("KeyboardInterrupt", e)
{after}
"""


def _interrupt_child(setup: str, call: str, after: str = "") -> tuple[float, str]:
    """Runs `setup`, then the long Rust call `call` in a Python child; sends SIGINT 1 s into
    the call, runs `after`, and returns (seconds from the signal to the child's exit, its
    output)."""
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD.format(setup=setup, call=call, after=after)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
    )
    line = child.stdout.readline()
    assert "started" in line, line + child.stdout.read()
    time.sleep(1.0)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=60)
    return time.monotonic() - sent, out


# One action of 200,000 SPH steps would run for minutes: the paper's controller at Z~ = -0.2
# keeps the board in the domain for the whole of its 10 s (the `baseline` table).
LONG = "controller='ode', target_z=-0.2, start_jitter_steps=0, control_interval=200000, episode_time=1e3"


@pytest.mark.parametrize(
    "make, action",
    [("SurfEnv(", "np.array([0.0], np.float32)"), ("SurfVectorEnv(2, ", "np.zeros((2, 1), np.float32)")],
    ids=["single", "vector"],
)
def test_ctrl_c_stops_a_long_step_within_a_second(cache, make, action):
    # and the next step is refused as before a reset, with gymnasium's ResetNeeded
    after = f"try:\n    env.step({action})\nexcept Exception as e:\n    print('then', type(e).__name__)"
    elapsed, out = _interrupt_child(
        f"env = surf_env.{make}cache_dir={cache!r}, {LONG})\nenv.reset(seed=0)", f"env.step({action})", after
    )
    assert "KeyboardInterrupt" in out and "finished" not in out, out
    assert elapsed < 2.0, (elapsed, out)
    assert "then ResetNeeded" in out, out


def test_ctrl_c_stops_a_relaxation(tmp_path):
    elapsed, out = _interrupt_child(
        f"env = surf_env.SurfEnv(cache_dir={str(tmp_path)!r}, scene='surf_board_3d')", "env.prepare()"
    )
    assert "KeyboardInterrupt" in out and "finished" not in out, out
    assert elapsed < 2.0, (elapsed, out)
    assert not list(tmp_path.glob("*.snap")), "an interrupted relaxation must cache nothing"


def test_the_cancel_flag_reaches_a_running_call():
    # The guard's own path, without SPH: a call that would sleep 30 s is interrupted.
    elapsed, out = _interrupt_child("", "surf_env._core._sleep_for_test(30.0)")
    assert "KeyboardInterrupt" in out and "finished" not in out, out
    assert elapsed < 1.0, (elapsed, out)


# -- copies -------------------------------------------------------------------------------------
@pytest.mark.parametrize("how", ["pickle", "deepcopy", "copy"])
def test_a_copy_is_independent_and_continues_bitwise(cache, how):
    env = SurfEnv(cache_dir=cache, controller="ode_residual", control_interval=5, start_jitter_steps=10)
    env.reset(seed=3)
    for x in (0.2, -0.4):
        env.step(a(x))
    twin = {"pickle": lambda e: pickle.loads(pickle.dumps(e)), "deepcopy": copy.deepcopy, "copy": copy.copy}[
        how
    ](env)
    assert twin._core is not env._core
    actions = [a(x) for x in (0.5, -0.1, 0.9, 0.0)]
    ours = [env.step(x) for x in actions]
    theirs = [twin.step(x) for x in actions]
    for o, t in zip(ours, theirs, strict=True):
        assert np.array_equal(o[0], t[0]) and o[1] == t[1] and o[4]["board"] == t[4]["board"]
    # The original's next reset does not touch the copy.
    env.reset(seed=5)
    assert twin.step(a(0.0))[4]["t"] > ours[-1][4]["t"]


def _three_steps(cache: str) -> bytes:
    env = SurfEnv(cache_dir=cache, **SHORT)
    obs, _ = env.reset(seed=3)
    for x in (0.2, -0.4, 0.0):
        obs, *_ = env.step(a(x))
    return obs.tobytes()


def _three_steps_into(cache: str, queue) -> None:
    queue.put(_three_steps(cache))


@pytest.mark.skipif(sys.platform != "linux", reason="fork is Linux's start method")
def test_an_env_steps_in_a_process_forked_after_the_pool_ran(cache):
    """No rayon thread survives a fork (gymnasium's AsyncVectorEnv forks its workers): a call
    that went to the parent's pool would wait forever in the child."""
    here = _three_steps(cache)  # the parent's thread pool has run
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_three_steps_into, args=(cache, queue))
    child.start()
    child.join(timeout=120)
    hung = child.is_alive()
    if hung:
        child.kill()
    assert not hung, "the forked child did not finish three env steps in 120 s"
    assert child.exitcode == 0
    assert queue.get(timeout=10) == here  # and bitwise the parent's


def test_an_env_before_its_first_reset_pickles(cache):
    env = pickle.loads(pickle.dumps(SurfEnv(cache_dir=cache, **SHORT)))
    obs, _ = env.reset(seed=1)
    assert obs.shape == (5,)


# -- vector env ---------------------------------------------------------------------------------
def test_make_vec_honours_max_episode_steps(cache):
    vec = gym.make_vec(
        "surf_env/Surf2D-v0", num_envs=2, max_episode_steps=3, cache_dir=cache, control_interval=5
    )
    vec.reset(seed=0)
    flags = []
    for _ in range(3):
        _, _, term, trunc, info = vec.step(np.zeros((2, 1), np.float32))
        flags.append(trunc.copy())
    assert not flags[0].any() and not flags[1].any() and flags[2].all()
    assert list(info["reason"]) == ["time_limit", "time_limit"]
    _, _, _, trunc, info = vec.step(np.zeros((2, 1), np.float32))  # the autoreset step
    assert not trunc.any() and list(info["reason"]) == ["reset", "reset"]


def test_a_single_env_cut_after_k_actions_says_time_limit(cache):
    # gymnasium.make's TimeLimit adds no reason; episode_time = K * control_interval * dt does
    dt = SurfEnv(cache_dir=cache).facts.info["dt"]
    env = gym.make("surf_env/Surf2D-v0", cache_dir=cache, episode_time=3 * 5 * dt, control_interval=5)
    env.reset(seed=0)
    ends = [env.step(a(0.0))[2:5] for _ in range(3)]
    assert [bool(t or tr) for t, tr, _ in ends] == [False, False, True]
    assert ends[-1][1] and ends[-1][2]["reason"] == "time_limit"
    limited = gym.make("surf_env/Surf2D-v0", cache_dir=cache, max_episode_steps=2, control_interval=5)
    limited.reset(seed=0)
    limited.step(a(0.0))
    _, _, _, truncated, info = limited.step(a(0.0))
    assert truncated and "reason" not in info  # as documented: TimeLimit's cut says nothing


def test_vector_infos_match_the_single_env_keys_and_masks(cache):
    single = SurfEnv(cache_dir=cache, **SHORT)
    single.reset(seed=0)
    _, _, _, _, sinfo = single.step(a(0.0))
    vec = SurfVectorEnv(2, cache_dir=cache, **SHORT)
    vec.reset(seed=0)
    _, _, _, _, vinfo = vec.step(np.zeros((2, 1), np.float32))
    for k in sinfo:
        assert k in vinfo, k
    assert "early_end_penalty" in vinfo and "early_end_penalty" in sinfo
    # No env ended: no reason, and the masks say so (as the single env omits the key).
    assert "reason" not in sinfo and not vinfo["_reason"].any() and not vinfo["_message"].any()


def test_scene_errors_name_the_scene_key(cache, tmp_path):
    with pytest.raises(ValueError, match="board.centre.*outside the domain"):
        SurfEnv(cache_dir=cache, overrides=["board.centre=[0.0, 5.0]"])
    with pytest.raises(ValueError, match="board.size.*longer than the domain"):
        SurfEnv(cache_dir=cache, overrides=["board.size=[0.06, 5.0]"])
    missing = tmp_path / "nothere.toml"
    with pytest.raises(ValueError, match="scene file .*nothere.toml` does not exist"):
        SurfEnv(cache_dir=cache, scene=str(missing))


def test_sb3_infos_carry_the_early_end_penalty(cache):
    pytest.importorskip("stable_baselines3")
    venv = surf_env.make_sb3_vec_env(2, cache_dir=cache, **SHORT)
    venv.reset()
    venv.step_async(np.zeros((2, 1), np.float32))
    _, _, _, infos = venv.step_wait()
    assert all(info["early_end_penalty"] == 0.0 for info in infos)


# -- soak ---------------------------------------------------------------------------------------
def test_the_soak_checks_what_it_says(cache, tmp_path):
    # A short soak: the fresh-process episode must match bitwise and nothing may be left open.
    # (The 1 % memory criterion needs the long run: benchmarks/soak.py's defaults.)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cmd = [sys.executable, os.path.join(root, "benchmarks", "soak.py"), "--steps", "320"]
    cmd += ["--num-envs", "8", "--steps-3d", "0", "--max-episode-steps", "10", "--max-growth", "100"]
    cmd += ["--cache-dir", cache, "--out", str(tmp_path)]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    import json

    result = json.loads((tmp_path / "soak.json").read_text())
    (phase,) = result["phases"]
    # 40 batch steps of 8 boards: a cut after 10 actions, then the autoreset step: 3 cuts each
    assert phase["steps"] == 320 and phase["episodes_ended"] == 24
    assert all(phase["checks"].values()) and result["fresh_process"]["surf_board_2d"]["equal"]
    bad = subprocess.run(cmd[:2] + ["--steps", "3", "--out", str(tmp_path)], capture_output=True, text=True)
    assert bad.returncode == 2 and "--steps must be at least --num-envs (32)" in bad.stderr
