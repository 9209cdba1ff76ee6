"""surf_env.SurfVectorEnv: bitwise equal to N single envs, NEXT_STEP autoreset, make_vec, errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import surf_env
from surf_env import SurfEnv, SurfVectorEnv

# 3 actions of 10 SPH steps per episode, then a time-limit truncation: the paper-exact 2D slice,
# whose dt = 5e-4 makes 0.015 s 30 steps (the default scene's 1.8e-4 would make 83).
SHORT = dict(
    scene="surf_board_2d",
    episode_time=0.015,
    control_interval=10,
    start_jitter_steps=10,
    target_z_range=(-0.3, -0.1),
)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache_vec"))


def actions_for(step, n):
    rng = np.random.default_rng(1000 + step)
    return rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)


def test_make_vec_returns_native_vector_env(cache):
    venv = gym.make_vec("surf_env/Surf2D-v0", num_envs=3, cache_dir=cache, **SHORT)
    assert isinstance(venv, SurfVectorEnv) and venv.num_envs == 3
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.single_action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert venv.action_space.shape == (3, 1) and venv.observation_space.shape == (3, 5)
    assert venv.observation_space.dtype == np.float32
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, 5) and obs.dtype == np.float32 and venv.observation_space.contains(obs)
    venv.close()
    venv.close()


def test_vector_equals_single_envs_bitwise_through_autoreset(cache):
    n, steps, seed = 3, 9, 42
    venv = SurfVectorEnv(n, cache_dir=cache, **SHORT)
    singles = [SurfEnv(cache_dir=cache, **SHORT) for _ in range(n)]
    vobs, vinfo = venv.reset(seed=seed)
    sobs = [s.reset(seed=seed + i)[0] for i, s in enumerate(singles)]
    assert vobs.tobytes() == np.stack(sobs).tobytes()
    assert np.array_equal(vinfo["target_z"], [s.target_z for s in singles])
    pending = [False] * n  # single envs that ended at the previous step (reset now, NEXT_STEP)
    ended_at = []
    for k in range(steps):
        acts = actions_for(k, n)
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(acts)
        for i, s in enumerate(singles):
            if pending[i]:
                # the step after the end: the vector env resets env i and ignores its action
                o, _ = s.reset()
                assert vobs[i].tobytes() == o.tobytes()
                assert vrew[i] == 0.0 and not vterm[i] and not vtrunc[i]
                assert vinfo["reason"][i] == "reset"
                pending[i] = False
                continue
            o, r, term, trunc, info = s.step(acts[i])
            assert vobs[i].tobytes() == o.tobytes(), (k, i)
            assert vrew[i] == r and bool(vterm[i]) == term and bool(vtrunc[i]) == trunc
            assert vinfo["Z"][i] == info["Z"] and vinfo["t"][i] == info["t"]
            # the board's exact float64 state, as the single env's info["board"]
            assert [vinfo["board"][key][i] for key in surf_env.BOARD_KEYS] == [
                info["board"][key] for key in surf_env.BOARD_KEYS
            ]
            if term or trunc:
                # the step at which the episode ends: its final observation, flags set
                ended_at.append((k, i, info.get("reason")))
                pending[i] = True
    # every env ran 3 steps, ended by the time limit, was reset, and ran again
    assert {(k, i) for k, i, _ in ended_at} >= {(2, 0), (2, 1), (2, 2), (6, 0), (6, 1), (6, 2)}
    assert all(r == "time_limit" for _, _, r in ended_at)
    assert vinfo["_Z"].all() and vinfo["_board"].all()


def test_thread_count_does_not_change_results(cache):
    out = []
    for threads in (1, 2):
        venv = SurfVectorEnv(4, cache_dir=cache, num_threads=threads, **SHORT)
        obs, _ = venv.reset(seed=5)
        trace = [obs]
        for k in range(4):
            trace.append(venv.step(actions_for(k, 4))[0])
        out.append(np.stack(trace).tobytes())
    assert out[0] == out[1]


def test_two_vector_envs_same_seed_same_obs(cache):
    a = SurfVectorEnv(2, cache_dir=cache, **SHORT)
    b = SurfVectorEnv(2, cache_dir=cache, **SHORT)
    assert a.reset(seed=3)[0].tobytes() == b.reset(seed=3)[0].tobytes()
    for k in range(5):
        assert a.step(actions_for(k, 2))[0].tobytes() == b.step(actions_for(k, 2))[0].tobytes()
    assert a.reset(seed=[3, 4])[0].tobytes() == b.reset(seed=[3, 4])[0].tobytes()


def test_vector_bad_actions_and_options(cache):
    venv = SurfVectorEnv(2, cache_dir=cache, **SHORT)
    with pytest.raises(gym.error.ResetNeeded):
        venv.step(np.zeros((2, 1), np.float32))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 1), np.float32))
    bad = np.zeros((2, 1), np.float32)
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        venv.step(bad)
    with pytest.raises(ValueError, match="not bool"):
        venv.step(np.ones((2, 1), bool))
    venv.step(np.zeros(2, np.float32))  # shape (N,) is accepted for a 1-D action
    with pytest.raises(ValueError, match="unknown reset option"):
        venv.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match="num_envs"):
        SurfVectorEnv(0, cache_dir=cache)
    with pytest.raises(ValueError, match="unknown scene"):
        SurfVectorEnv(2, scene="nope", cache_dir=cache)


def test_vector_blow_up_ends_only_that_env(cache):
    venv = SurfVectorEnv(2, cache_dir=cache, **dict(SHORT, episode_time=0.5, t_range=(-1e5, 1e5)))
    venv.reset(seed=0)
    acts = np.array([[1.0], [5e-6]], np.float32)  # env 0: T = 1e5; env 1: T = 0.5 (a = 5e-6)
    for _ in range(50):
        obs, rew, term, trunc, info = venv.step(acts)
        if term[0]:
            break
    assert term[0] and info["reason"][0] in ("blow_up", "capsized", "left_domain")
    assert not term[1] and np.all(np.isfinite(obs))
    obs, rew, term, trunc, info = venv.step(acts)  # env 0 autoresets, env 1 goes on
    assert info["reason"][0] == "reset" and rew[0] == 0.0 and info["substeps"][1] == 10


def test_vector_render_and_trace(cache):
    venv = SurfVectorEnv(2, cache_dir=cache, render_mode="rgb_array", record_trace=True, **SHORT)
    venv.reset(seed=0)
    _, rew, _, _, info = venv.step(np.zeros((2, 1), np.float32))
    for i in range(2):
        tr = info["Z_trace"][i]
        assert len(tr) == 10 and rew[i] == pytest.approx(-np.mean(np.abs(tr - info["target_z"][i])))
    frames = venv.render()
    assert len(frames) == 2 and frames[0].dtype == np.uint8 and frames[0].ndim == 3
    assert not np.array_equal(frames[0], frames[1])  # different targets and starts


def test_sync_vector_env_over_surfenv_matches(cache):
    """gymnasium's own SyncVectorEnv over SurfEnvs (same NEXT_STEP mode) agrees with the native one."""
    n = 2
    sync = gym.vector.SyncVectorEnv([lambda: SurfEnv(cache_dir=cache, **SHORT) for _ in range(n)])
    native = SurfVectorEnv(n, cache_dir=cache, **SHORT)
    assert sync.reset(seed=9)[0].tobytes() == native.reset(seed=9)[0].tobytes()
    for k in range(7):
        a = actions_for(k, n)
        so, sr, st, stt, _ = sync.step(a)
        no, nr, nt, ntt, _ = native.step(a)
        assert so.tobytes() == no.tobytes() and np.array_equal(sr, nr)
        assert np.array_equal(st, nt) and np.array_equal(stt, ntt)
    sync.close()
    assert surf_env.SurfVectorEnv is SurfVectorEnv


def test_vector_env_refuses_pickle_and_says_how_to_rebuild(cache):
    import pickle

    venv = SurfVectorEnv(2, cache_dir=cache, profile="paper", max_episode_steps=3, **SHORT)
    with pytest.raises(TypeError, match=r"does not pickle.*make_kwargs"):
        pickle.dumps(venv)
    kwargs = venv.settings.make_kwargs()
    again = SurfVectorEnv(venv.num_envs, max_episode_steps=venv.max_episode_steps, **kwargs)
    assert again.settings.make_kwargs() == kwargs  # the same settings, the profile set once
    assert kwargs["overrides"].count('numerics.profile="paper"') == 1
    assert again.facts.info["profile"] == "paper" and again.max_episode_steps == 3
    a, _ = venv.reset(seed=4)
    b, _ = again.reset(seed=4)
    assert np.array_equal(a, b)
    venv.close()
    again.close()
