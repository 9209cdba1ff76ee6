"""surf_env.SurfEnv: registration, both checkers, determinism, reward, errors, blow-up, render.

Needs `pip install .` first. Uses the 2D scene (its relaxation takes ~2 s, cached in a temp dir
per test module); the 3D checks relax their scenes and are marked slow (SURF_ENV_SLOW=1).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import warnings

import gymnasium as gym
import numpy as np
import pytest

import surf_env
from surf_env import SurfEnv

SLOW = pytest.mark.skipif(
    not os.environ.get("SURF_ENV_SLOW"), reason="relaxes a 3D scene: set SURF_ENV_SLOW=1"
)
# Short episodes: well inside the time the 2D flow runs before it blows up.
SHORT = dict(episode_time=0.05, control_interval=10, start_jitter_steps=10)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache"))


def make(cache, **kw):
    args = dict(SHORT)
    args.update(kw)
    return SurfEnv(cache_dir=cache, **args)


def rollout(env, seed, actions, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        if term or trunc:
            break
    return np.array(out)


ACTIONS = [np.array([a], np.float32) for a in (0.3, -0.2, 0.9, -1.0, 0.0, 0.5)]


def test_ids_are_registered_with_vector_entry_points():
    for env_id, scene in surf_env.ENV_SCENES.items():
        spec = gym.spec(env_id)
        assert spec.kwargs["scene"] == scene
        assert spec.vector_entry_point == "surf_env.vector:SurfVectorEnv"
        env = gym.make(env_id)  # builds the env; the relaxation waits for the first reset
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        assert env.observation_space.dtype == np.float32 and env.observation_space.shape == (5,)
        assert env.unwrapped.facts.dimension == (2 if "2D" in env_id else 3)
        env.close()


def test_each_scene_has_its_own_name_not_a_version_of_another():
    # Gymnasium reads -vN as versions of one env and tells users of an older one to upgrade.
    ids = [i for i in gym.registry if i.startswith("surf_env/")]
    names = [gym.spec(i).name for i in ids]
    assert len(set(names)) == len(names), sorted(names)
    assert "surf_env/SheetWave3DSteep-v0" in ids and "surf_env/SheetWave3D-v1" not in ids
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # "... is out of date" would raise here
        gym.make("surf_env/SheetWave3D-v0").close()


def test_ids_name_their_profile_and_each_has_a_paper_scheme_twin():
    for env_id, scene in surf_env.ENV_SCENES.items():
        env = gym.make(env_id)
        profile = env.unwrapped.facts.info["profile"]
        env.close()
        if env_id == "surf_env/Surf2DStable-v0":  # numerics of its own
            assert profile == "paper"
            assert env_id not in surf_env.PAPER_SCHEME_IDS.values()
            continue
        assert profile == "robust", env_id
        twins = [t for t, of in surf_env.PAPER_SCHEME_IDS.items() if of == env_id]
        assert len(twins) == 1 and twins[0].endswith("PaperScheme-v" + env_id.rsplit("-v", 1)[1])
        paper = gym.make(twins[0])
        info = paper.unwrapped.facts.info
        assert (info["name"], info["profile"], info["artificial_viscosity"]) == (scene, "paper", 0.03)
        paper.close()
        # the argument does the same; an override of one of the profile's keys still wins
        argued = surf_env.SurfEnv(scene=scene, profile="paper", overrides=["numerics.artificial_viscosity=0"])
        assert (argued.facts.info["profile"], argued.facts.info["artificial_viscosity"]) == ("paper", 0.0)
        argued.close()


def test_an_unknown_profile_is_refused_by_name():
    with pytest.raises(ValueError, match=r"profile must be one of \('paper', 'robust'\)"):
        surf_env.SurfEnv(profile="fast")


def test_make_with_module_prefix_without_import():
    code = (
        "import gymnasium as g; e = g.make('surf_env:surf_env/Surf2D-v0'); print(type(e.unwrapped).__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "SurfEnv"


def test_gymnasium_check_env_2d(cache):
    from gymnasium.utils.env_checker import check_env

    env = gym.make("surf_env/Surf2D-v0", cache_dir=cache, render_mode="rgb_array", **SHORT)
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


def test_sb3_check_env_2d(cache):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    env = gym.make("surf_env/Surf2D-v0", cache_dir=cache, **SHORT)
    check_env(env.unwrapped, warn=True)
    env.close()


@pytest.mark.parametrize(
    "env_id",
    [
        "surf_env/Surf3D-v0",  # the coarse 3D scene relaxes in ~15 s
        pytest.param("surf_env/SurfPaper3D-v0", marks=[SLOW, pytest.mark.slow]),  # minutes
    ],
)
def test_checkers_3d(env_id, cache):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, cache_dir=cache, episode_time=0.02, control_interval=5, start_jitter_steps=2)
    check_env(env.unwrapped)
    try:
        from stable_baselines3.common.env_checker import check_env as sb3_check
    except ImportError:
        pass
    else:
        sb3_check(env.unwrapped)
    env.close()


def test_render_3d_side_view(cache):
    env = SurfEnv(scene="surf_board_3d_coarse", render_mode="rgb_array", cache_dir=cache, **SHORT)
    env.reset(seed=0)
    env.step(np.zeros(1, np.float32))
    frame = env.render()
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    assert ((b > 150) & (r < 120)).mean() > 0.1  # water
    assert ((r > 200) & (g > 110) & (g < 170) & (b < 60)).sum() > 300  # board


def test_same_seed_same_actions_bitwise(cache):
    a = make(cache)
    first = rollout(a, 7, ACTIONS)
    again = rollout(a, 7, ACTIONS)
    b = make(cache)
    other = rollout(b, 7, ACTIONS)
    assert first.shape[0] > 3
    assert first.tobytes() == again.tobytes() == other.tobytes()
    # another seed draws another start (warm-up and target)
    assert rollout(b, 8, ACTIONS).tobytes() != first.tobytes()


def test_reset_draws_and_options(cache):
    env = make(cache, target_z_range=(-0.3, -0.1), start_jitter_steps=10)
    seen = set()
    for s in range(6):
        _, info = env.reset(seed=s)
        assert -0.3 <= info["target_z"] <= -0.1 and 0 <= info["warmup_steps"] <= 10
        seen.add((round(info["target_z"], 9), info["warmup_steps"]))
    assert len(seen) == 6
    obs, info = env.reset(seed=0, options={"target_z": -0.25, "warmup_steps": 0})
    assert info["target_z"] == -0.25 and info["warmup_steps"] == 0
    # the first SPH step at or after the release (dt = 1.8e-4 does not divide 1.5 s)
    release, dt = env.facts.info["release_time"], env.facts.dt
    assert release - 1e-12 <= info["t"] < release + dt
    scale = env.unwrapped.obs_scale if hasattr(env, "unwrapped") else env.obs_scale
    # at the release the board is at the scene's centre and at rest
    assert obs[0] * scale[0] == pytest.approx(env.facts.info["board_centre"][-1] + 0.25, abs=1e-6)
    assert obs[1] == 0.0 and obs[4] == 0.0


def test_start_kicks_are_seeded_and_reach_the_board(cache):
    # Without kick ranges the stream is that of envs without kicks (same target and warm-up).
    plain, kicked = make(cache), make(cache, start_velocity=0.3, start_pitch_rate=0.5)
    _, p = plain.reset(seed=3)
    obs, k = kicked.reset(seed=3)
    assert (p["target_z"], p["warmup_steps"]) == (k["target_z"], k["warmup_steps"])
    assert p["start_velocity"] == p["start_pitch_rate"] == 0.0
    assert 0 < abs(k["start_velocity"]) <= 0.3 and 0 < abs(k["start_pitch_rate"]) <= 0.5
    _, again = kicked.reset(seed=3)
    keys = ("start_velocity", "start_pitch_rate")
    assert [again[n] for n in keys] == [k[n] for n in keys]
    # a fixed kick at the release: the board's dZ/dt and pitch rate are the kick
    obs, info = kicked.reset(
        seed=0, options={"warmup_steps": 0, "start_velocity": -0.2, "start_pitch_rate": 0.4}
    )
    b = info["board"]
    assert b["V"] == pytest.approx(-0.2, abs=1e-12) and b["omega"] == pytest.approx(0.4, abs=1e-12)
    scale = kicked.obs_scale
    assert obs[1] * scale[1] == pytest.approx(-0.2, rel=1e-6)
    assert obs[3] * scale[3] == pytest.approx(0.4, rel=1e-6)
    with pytest.raises(ValueError, match="start_velocity"):
        make(cache, start_velocity=-0.1)
    with pytest.raises(ValueError, match="start_pitch_rate"):
        make(cache, start_pitch_rate=11.0)
    with pytest.raises(ValueError, match="start_velocity"):
        kicked.reset(seed=0, options={"start_velocity": 6.0})


def test_pose_kicks_move_and_tilt_the_board_and_keep_the_velocity_stream(cache):
    # A pose range draws after the velocity kicks: those, the target and the warm-up stay.
    kicked = make(cache, start_velocity=0.3, start_pitch_rate=0.5)
    posed = make(cache, start_velocity=0.3, start_pitch_rate=0.5, start_offset=0.03, start_pitch=0.04)
    _, k = kicked.reset(seed=5)
    _, p = posed.reset(seed=5)
    same = ("target_z", "warmup_steps", "start_velocity", "start_pitch_rate")
    assert [k[n] for n in same] == [p[n] for n in same]
    assert k["start_offset"] == k["start_pitch"] == 0.0
    assert 0 < abs(p["start_offset"]) <= 0.03 and 0 < abs(p["start_pitch"]) <= 0.04
    # a fixed pose at the release: Z and theta_hat move by it, the velocities do not change
    fixed = {"warmup_steps": 0, "start_velocity": 0.0, "start_pitch_rate": 0.0}
    _, rest = posed.reset(seed=0, options={**fixed, "start_offset": 0.0, "start_pitch": 0.0})
    _, moved = posed.reset(seed=0, options={**fixed, "start_offset": -0.02, "start_pitch": 0.03})
    a, b = rest["board"], moved["board"]
    assert b["Z"] - a["Z"] == pytest.approx(-0.02, abs=1e-12)
    assert b["theta_hat"] - a["theta_hat"] == pytest.approx(0.03, abs=1e-12)
    assert (b["V"], b["omega"]) == (a["V"], a["omega"])
    # the episode runs on from the moved board
    _, _, term, _, info = posed.step(np.array([0.0], np.float32))
    assert not term, info["reason"]
    with pytest.raises(ValueError, match="start_offset"):
        make(cache, start_offset=0.5)
    with pytest.raises(ValueError, match="start_pitch"):
        posed.reset(seed=0, options={"start_pitch": 0.6})


def test_reward_is_minus_mean_abs_error_and_truncation(cache):
    dt = make(cache).facts.dt
    env = make(cache, record_trace=True, episode_time=5 * 20 * dt, control_interval=20)  # 5 full intervals
    obs, info0 = env.reset(seed=3)
    target = info0["target_z"]
    rewards, traces, n = [], [], 0
    while True:
        obs, r, term, trunc, info = env.step(np.array([0.0], np.float32))
        n += 1
        assert isinstance(r, float) and type(term) is bool and type(trunc) is bool
        tr = info["Z_trace"]
        assert len(tr) == info["substeps"]
        assert r == pytest.approx(-np.mean(np.abs(tr - target)), rel=1e-12)
        assert info["Z"] == pytest.approx(tr[-1], abs=1e-6)
        rewards.append(r)
        traces.append(tr)
        if term or trunc:
            break
    assert trunc and not term and info["reason"] == "time_limit"
    z = np.concatenate(traces)
    assert len(z) == 100 and n == 5
    assert info["t"] == pytest.approx(info0["t"] + 100 * dt)
    # the return is the positional error (4.1) over the episode, times -(number of intervals)
    assert sum(rewards) == pytest.approx(-n * np.mean(np.abs(z - target)), rel=1e-12)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.array([0.0], np.float32))


def test_an_episode_cut_short_is_charged_the_return_of_staying(cache):
    # A board forced out by an extreme T: the last reward adds the discounted return of staying
    # at the exit error (left_domain) or at the worst error the domain allows (capsized,
    # blow_up) for the intervals it did not run.
    interval, episode_time = 10, 2.0
    for discount in (1.0, 0.9):
        env = make(
            cache, record_trace=True, episode_time=episode_time, control_interval=interval, discount=discount
        )
        _, info0 = env.reset(seed=1)
        target, steps = info0["target_z"], 0
        for _ in range(400):
            _, r, term, trunc, info = env.step(np.array([-1.0], np.float32))  # T = -1: nose up
            steps += info["substeps"]
            if term or trunc:
                break
        assert term and not trunc and info["reason"] in ("left_domain", "capsized", "blow_up")
        remaining = round(episode_time / env.facts.dt) - steps
        assert remaining > 0
        if info["reason"] == "left_domain":
            error = abs(info["Z"] - target)
        else:
            error = max(target - env.facts.z_min, env.facts.z_max - target)
        k = remaining / interval
        penalty = -error * (k if discount == 1.0 else (1 - discount**k) / (1 - discount))
        assert info["early_end_penalty"] == pytest.approx(penalty, rel=1e-9)
        if discount < 1.0:
            assert -error / (1 - discount) <= info["early_end_penalty"] < 0
        mean_error = np.mean(np.abs(info["Z_trace"] - target))
        assert r == pytest.approx(-mean_error + penalty, rel=1e-9)


def test_action_map_reaches_t(cache):
    env = make(cache, control_interval=1)
    env.reset(seed=0)
    for a, t in [(-1.0, -1.0), (0.0, 0.5), (1.0, 2.0), (5.0, 2.0)]:
        _, _, _, _, info = env.step(np.array([a], np.float32))
        assert info["T"] == pytest.approx(t)
    assert surf_env.action_to_ratio([0.5], (-1.0, 2.0))[0] == pytest.approx(1.25)
    assert surf_env.ratio_to_action(1.25, (-1.0, 2.0)) == pytest.approx(0.5)


def test_ode_mode_is_the_papers_controller_and_ignores_actions(cache):
    a = make(cache, controller="ode")
    b = make(cache, controller="ode")
    ra = rollout(a, 1, [np.array([1.0], np.float32)] * 4)
    rb = rollout(b, 1, [np.array([-1.0], np.float32)] * 4)
    assert ra.tobytes() == rb.tobytes()
    # T of (2.13) stays inside the default action range
    a.reset(seed=1)
    for _ in range(4):
        _, _, _, _, info = a.step(np.zeros(1, np.float32))
        assert -1.0 < info["T"] < 2.0 and info["T"] != 0.5


def test_warmup_is_equal_feet_in_every_mode(cache):
    # the start perturbation is the same whatever acts after it; the controller starts after it
    opts = {"target_z": -0.4, "warmup_steps": 15}
    starts = [
        make(cache, controller=c).reset(seed=0, options=opts)[0] for c in ("none", "ode", "ode_residual")
    ]
    assert starts[0].tobytes() == starts[1].tobytes() == starts[2].tobytes()
    ode, none = make(cache, controller="ode"), make(cache, controller="none")
    ode.reset(seed=0, options=opts)
    none.reset(seed=0, options=opts)
    assert ode.step(np.zeros(1, np.float32))[4]["T"] != none.step(np.zeros(1, np.float32))[4]["T"] == 0.5


def test_ode_residual_mode_adds_the_action_to_the_odes_t(cache):
    ode = make(cache, controller="ode")
    res = make(cache, controller="ode_residual")
    assert res.settings.t_range == (-0.5, 0.5)
    zero = [np.zeros(1, np.float32)] * 4
    # a = 0 is the paper's controller, bitwise
    assert rollout(ode, 1, zero).tobytes() == rollout(res, 1, zero).tobytes()
    # a = 0.5 maps to dT = 0.25: the first step's T is the ODE's plus 0.25 (same state at reset)
    ode.reset(seed=2)
    res.reset(seed=2)
    t_ode = ode.step(np.zeros(1, np.float32))[4]["T"]
    t_res = res.step(np.array([0.5], np.float32))[4]["T"]
    assert t_res != t_ode
    assert abs(t_res - (t_ode + 0.25)) < 1e-3  # T is the interval mean; it drifts with the state


def test_observations_are_fresh_arrays(cache):
    env = make(cache)
    o1, _ = env.reset(seed=0)
    o2, *_ = env.step(np.zeros(1, np.float32))
    o3, *_ = env.step(np.zeros(1, np.float32))
    for o in (o1, o2, o3):
        assert o.dtype == np.float32 and o.shape == (5,) and o.flags.writeable and o.flags.owndata
    assert not np.shares_memory(o2, o3)
    o2[:] = 99.0  # writing one must not touch the env or the next observation
    o4, *_ = env.step(np.zeros(1, np.float32))
    assert not np.any(o4 == 99.0)


@pytest.mark.parametrize(
    "action, match",
    [
        (np.array([np.nan], np.float32), "finite"),
        (np.array([np.inf], np.float32), "finite"),
        (np.zeros(2, np.float32), "shape"),
        (np.zeros((1, 1), np.float32), "shape"),
        ("fast", "numeric"),
        (True, "not bool"),
        (np.array([False]), "not bool"),
    ],
)
def test_bad_actions_raise(cache, action, match):
    env = make(cache)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)
    env.step(np.zeros(1, np.float32))  # the env is still usable


def test_bad_construction_raises_named_errors(cache):
    with pytest.raises(ValueError, match=r"unknown scene `no_such_scene`.*surf_board_2d"):
        SurfEnv(scene="no_such_scene", cache_dir=cache)
    with pytest.raises(ValueError, match="has no \\[board\\]"):
        SurfEnv(scene="surf_flow_2d", cache_dir=cache)
    with pytest.raises(ValueError, match="controller"):
        SurfEnv(controller="pid", cache_dir=cache)
    with pytest.raises(ValueError, match="control_interval"):
        SurfEnv(control_interval=0, cache_dir=cache)
    with pytest.raises(ValueError, match="episode_time"):
        SurfEnv(episode_time=-1.0, cache_dir=cache)
    with pytest.raises(ValueError, match="t_range"):
        SurfEnv(t_range=(1.0, 1.0), cache_dir=cache)
    with pytest.raises(ValueError, match="fluid.hh|hh"):
        SurfEnv(overrides=["fluid.hh=0.02"], cache_dir=cache)
    with pytest.raises(ValueError, match="fluid.h"):
        SurfEnv(overrides=["fluid.h=-1.0"], cache_dir=cache)
    # a malformed override is named by the Python argument, not the command line's --set
    for bad in (["nonsense"], ["fluid.h=abc"]):
        with pytest.raises(ValueError, match=r"`overrides`") as err:
            SurfEnv(overrides=bad, cache_dir=cache)
        assert "--set" not in str(err.value)
    with pytest.raises(ValueError, match="target_z_range"):
        SurfEnv(target_z_range=(-5.0, 0.0), cache_dir=cache)
    with pytest.raises(ValueError, match="render_mode"):
        SurfEnv(render_mode="human3d", cache_dir=cache)


def test_bad_reset_options_raise(cache):
    env = make(cache)
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['target'\]"):
        env.reset(seed=0, options={"target": -0.2})
    with pytest.raises(ValueError, match="target_z"):
        env.reset(seed=0, options={"target_z": float("nan")})
    with pytest.raises(ValueError, match="target_z"):
        env.reset(seed=0, options={"target_z": 3.0})
    with pytest.raises(ValueError, match="warmup_steps"):
        env.reset(seed=0, options={"warmup_steps": -3})


def test_blow_up_terminates_with_reason(cache):
    # T = 1e5 on one foot throws the board through the kernel support in a few steps.
    env = make(cache, t_range=(-1e5, 1e5), episode_time=0.5)
    env.reset(seed=0)
    for _ in range(50):
        obs, r, term, trunc, info = env.step(np.array([1.0], np.float32))
        if term or trunc:
            break
    assert term and not trunc
    assert info["reason"] in ("blow_up", "capsized", "left_domain")
    if info["reason"] == "blow_up":
        assert "numerical blow-up" in info["message"]
    assert np.all(np.isfinite(obs)) and np.isfinite(r)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.zeros(1, np.float32))
    env.reset(seed=0)  # and it starts again cleanly
    env.step(np.zeros(1, np.float32))


def test_flow_blow_up_is_terminated_or_raised(cache):
    """The paper-exact 2D flow (the paper's profile, inviscid) blows up (density bound) 0.1-0.3 s
    after the release: run the ODE controller until the episode ends and check how it ends."""
    paper = dict(scene="surf_board_2d", profile="paper", overrides=["numerics.artificial_viscosity=0"])
    env = make(cache, controller="ode", episode_time=10.0, control_interval=50, start_jitter_steps=0, **paper)
    env.reset(seed=0)
    for _ in range(400):
        obs, r, term, trunc, info = env.step(np.zeros(1, np.float32))
        if term or trunc:
            break
    assert term and info["reason"] == "blow_up", info["reason"]
    assert info["message"].startswith("numerical blow-up at step")
    raiser = make(
        cache,
        controller="ode",
        episode_time=10.0,
        control_interval=50,
        start_jitter_steps=0,
        blowup="raise",
        **paper,
    )
    raiser.reset(seed=0)
    with pytest.raises(surf_env.BlowUpError, match="numerical blow-up at step"):
        for _ in range(400):
            raiser.step(np.zeros(1, np.float32))


def test_relaxation_blow_up_raises_project_exception(tmp_path):
    env = SurfEnv(overrides=["numerics.max_density_error=1e-9"], cache_dir=str(tmp_path), **SHORT)
    with pytest.raises(surf_env.BlowUpError, match="numerical blow-up at step 1 .*max_density_error"):
        env.reset(seed=0)
    assert issubclass(surf_env.BlowUpError, surf_env.SurfEnvError)


def test_rust_panic_does_not_cross():
    with pytest.raises(surf_env.SurfEnvError, match="deliberate test panic"):
        surf_env._core._panic_for_test()


def test_close_twice_and_closed_errors(cache):
    env = make(cache)
    env.reset(seed=0)
    env.close()
    env.close()
    with pytest.raises(gym.error.ClosedEnvironmentError):
        env.step(np.zeros(1, np.float32))


def test_render_rgb_array_shows_water_board_and_target(cache):
    env = make(cache, render_mode="rgb_array")
    env.reset(seed=0, options={"target_z": 0.1})
    env.step(np.zeros(1, np.float32))
    frame = env.render()
    f = env.facts
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[1] == round((f.z_max - f.z_min) * 500)
    assert frame.shape[0] == round((f.y_max - f.y_min + 3 * f.info["h"]) * 500)
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    water = (b > 150) & (r < 120)
    board = (r > 200) & (g > 110) & (g < 170) & (b < 60)
    target = (g > 140) & (r < 30) & (b < 90)
    assert water.mean() > 0.1 and board.sum() > 500 and target.sum() > 100
    # the target line sits at Z~ = 0.1: column (0.1 - z_min) * 500
    cols = np.flatnonzero(target.any(axis=0))
    assert abs(cols.mean() - (0.1 - f.z_min) * 500) < 3
    # the board lies around its centre Z
    bcols = np.flatnonzero(board.any(axis=0))
    assert abs(bcols.mean() - (env.facts.info["board_centre"][-1] - f.z_min) * 500) < 30


def test_record_video_wrapper(cache, tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    videos = tmp_path / "videos"
    env = RecordVideo(
        make(cache, render_mode="rgb_array"),
        str(videos),
        episode_trigger=lambda e: True,
        disable_logger=True,
    )
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(1, np.float32))
        done = term or trunc
    env.close()
    mp4 = [p for p in videos.iterdir() if p.suffix == ".mp4"]
    assert mp4 and mp4[0].stat().st_size > 1000


def test_gil_is_released_while_rust_steps(cache):
    import threading

    env = make(cache, control_interval=200, episode_time=0.1)
    env.reset(seed=0, options={"warmup_steps": 0})
    t0 = time.perf_counter()
    env.step(np.zeros(1, np.float32))
    step_time = time.perf_counter() - t0
    env.reset(seed=0, options={"warmup_steps": 0})
    worker = threading.Thread(target=lambda: env.step(np.zeros(1, np.float32)))
    gaps, last = [], time.perf_counter()
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    worker.join()
    # Python kept running in this thread during the Rust step (with the GIL held the loop would
    # stall for the whole step).
    assert len(gaps) > 100 and max(gaps) < 0.5 * step_time, (max(gaps), step_time)
