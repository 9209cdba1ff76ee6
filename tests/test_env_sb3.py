"""surf_env's stable-baselines3 VecEnv: SB3 conventions (same-step reset, terminal_observation,
TimeLimit.truncated), seed/get_attr/set_attr/env_method, and a short PPO run. Skipped cleanly
without stable-baselines3 (`pip install .[train]`)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import VecEnv  # noqa: E402

import surf_env  # noqa: E402
from surf_env import SurfEnv, make_sb3_vec_env  # noqa: E402

# 3 actions of 10 SPH steps on the paper-exact 2D slice (dt = 5e-4), then the time limit.
SHORT = dict(scene="surf_board_2d", episode_time=0.015, control_interval=10, start_jitter_steps=10)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache_sb3"))


def test_sb3_vec_env_conventions(cache):
    n = 2
    venv = make_sb3_vec_env(n, cache_dir=cache, **SHORT)
    assert isinstance(venv, VecEnv) and venv.num_envs == n
    assert venv.seed(11) == [11, 12]
    obs = venv.reset()
    singles = [SurfEnv(cache_dir=cache, **SHORT) for _ in range(n)]
    sobs = np.stack([s.reset(seed=11 + i)[0] for i, s in enumerate(singles)])
    assert obs.tobytes() == sobs.tobytes()
    acts = np.array([[0.2], [-0.4]], np.float32)
    for k in range(3):
        obs, rew, dones, infos = venv.step(acts)
        assert rew.dtype == np.float32 and dones.dtype == np.bool_ and len(infos) == n
        single = [s.step(acts[i]) for i, s in enumerate(singles)]
        # the exact board state after the step, also for the envs that end and are reset now
        assert [infos[i]["board"] for i in range(n)] == [
            {key: info["board"][key] for key in surf_env.BOARD_KEYS} for *_, info in single
        ]
        if k < 2:
            assert not dones.any() and obs.tobytes() == np.stack([o for o, *_ in single]).tobytes()
    # the third step ends both episodes by the time limit: SB3 resets within the same step
    assert dones.all()
    for i, s in enumerate(singles):
        final = single[i][0]
        assert infos[i]["terminal_observation"].tobytes() == final.tobytes()
        assert infos[i]["TimeLimit.truncated"] is True and infos[i]["reason"] == "time_limit"
        reset_obs, reset_info = s.reset()
        assert obs[i].tobytes() == reset_obs.tobytes()  # the same draw as the single env's next reset
        assert venv.reset_infos[i]["board"] == {key: reset_info["board"][key] for key in surf_env.BOARD_KEYS}
    venv.close()


def test_sb3_attrs_and_methods(cache):
    venv = make_sb3_vec_env(3, cache_dir=cache, render_mode="rgb_array", **SHORT)
    venv.reset()
    assert venv.get_attr("render_mode") == ["rgb_array"] * 3
    tz = venv.get_attr("target_z")
    assert len(tz) == 3 and all(isinstance(t, float) for t in tz)
    venv.set_attr("tag", "a", indices=[1])
    assert venv.get_attr("tag", indices=1) == ["a"]
    frames = venv.env_method("render", indices=[0, 2])
    assert len(frames) == 2 and frames[0].ndim == 3
    assert venv.env_is_wrapped(object) == [False] * 3
    assert len(venv.get_images()) == 3
    venv.close()


def test_sb3_terminated_is_not_truncated(cache):
    venv = make_sb3_vec_env(1, cache_dir=cache, **dict(SHORT, episode_time=0.5, t_range=(-1e5, 1e5)))
    venv.reset()
    for _ in range(50):
        _, _, dones, infos = venv.step(np.array([[1.0]], np.float32))
        if dones[0]:
            break
    assert dones[0] and infos[0]["TimeLimit.truncated"] is False
    assert "terminal_observation" in infos[0] and infos[0]["reason"] != "time_limit"


def test_ppo_trains_on_the_native_batch(cache):
    from stable_baselines3 import PPO

    venv = make_sb3_vec_env(2, cache_dir=cache, **dict(SHORT, episode_time=0.05))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=64)
    obs = venv.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2, 1)
    venv.close()


def test_sb3_partial_reset_leaves_the_other_envs_alone(cache):
    # env 0 capsizes under an extreme T while env 1 goes on: env 1 must follow the single env
    # step for step, also across the step at which env 0 is reset (no hidden extra step).
    kw = dict(SHORT, episode_time=0.5, t_range=(-1e5, 1e5))
    venv = make_sb3_vec_env(2, cache_dir=cache, **kw)
    venv.seed(5)
    venv.reset()
    single = SurfEnv(cache_dir=cache, **kw)
    single.reset(seed=6)
    acts = np.array([[1.0], [0.0]], np.float32)
    reset_seen = False
    for _ in range(20):
        obs, _, dones, _ = venv.step(acts)
        sobs, _, sterm, strunc, _ = single.step(acts[1])
        assert not (sterm or strunc)
        assert obs[1].tobytes() == sobs.tobytes()
        reset_seen |= bool(dones[0])
        if reset_seen and not dones[0]:
            break
    assert reset_seen, "env 0 never ended: the test needs a faster capsize"
    assert not dones[1]
    venv.close()
    single.close()
