"""The env's Python arguments fuzzed with hypothesis: every constructor call, action and reset
option either works or raises ValueError/TypeError naming what is wrong, never another
exception, a crash or a hang. ~5,000 cases on the 2D scene (its relaxation is cached once)."""

from __future__ import annotations

import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import surf_env  # noqa: E402
from surf_env import SurfEnv, SurfVectorEnv  # noqa: E402


def fast(n: int) -> settings:
    """n derandomized cases, no deadline (a reset may relax the scene), no health checks."""
    return settings(max_examples=n, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)


anything = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.complex_numbers(),
    st.text(max_size=8),
    st.lists(st.floats(-3, 3), max_size=3),
)
plausible_int = st.one_of(st.integers(-3, 50), anything)
plausible_float = st.one_of(st.floats(-1.0, 1.0), anything)

constructor_kwargs = st.fixed_dictionaries(
    {},
    optional={
        "controller": st.one_of(st.sampled_from(sorted(surf_env.CONTROLLERS)), anything),
        "control_interval": plausible_int,
        "episode_time": st.one_of(st.floats(0.0, 1.0), anything),
        "t_range": st.one_of(st.tuples(plausible_float, plausible_float), anything),
        "target_z": plausible_float,
        "target_z_range": st.one_of(st.tuples(plausible_float, plausible_float), anything),
        "start_jitter_steps": plausible_int,
        "num_threads": st.one_of(st.integers(-2, 12), anything),
        "overrides": st.one_of(
            st.lists(st.sampled_from(["fluid.h=0.0", "control.mu=2.0", "board.centre=[0.0, 9.0]", "x=1"])),
            anything,
        ),
        "blowup": st.one_of(st.sampled_from(["terminate", "raise"]), anything),
        "record_trace": st.booleans(),
        "start_velocity": plausible_float,
        "start_pitch_rate": plausible_float,
        "start_offset": plausible_float,
        "start_pitch": plausible_float,
    },
)


def _expected(e: Exception) -> bool:
    return isinstance(e, (ValueError, TypeError)) and str(e).strip() != ""


@fast(2000)
@given(kwargs=constructor_kwargs)
def test_constructor_arguments_never_crash(tmp_path_factory, kwargs):
    cache = str(tmp_path_factory.getbasetemp() / "fuzz_cache")
    try:
        env = SurfEnv(cache_dir=cache, **kwargs)
    except Exception as e:  # noqa: BLE001 - the property is about which exceptions
        assert _expected(e), f"{type(e).__name__}: {e} for {kwargs}"
        return
    assert env.settings.control_interval >= 1
    env.close()


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    e = SurfEnv(cache_dir=str(tmp_path_factory.mktemp("fuzz_env")), episode_time=0.05, control_interval=2)
    e.reset(seed=0)
    return e


actions = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(lambda x: np.array([x], np.float64)),
    st.lists(st.floats(-5, 5), min_size=0, max_size=3).map(np.array),
    st.integers(-5, 5),
    anything,
    st.just(np.array([[0.1]])),
    st.just(np.array(["a"])),
)


@fast(2000)
@given(action=actions)
def test_actions_never_crash(env, action):
    try:
        _, reward, term, trunc, _ = env.step(action)
    except Exception as e:  # noqa: BLE001
        assert _expected(e), f"{type(e).__name__}: {e} for {action!r}"
        return
    assert math.isfinite(reward)
    if term or trunc:
        env.reset(seed=1)


options = st.fixed_dictionaries(
    {},
    optional={
        "target_z": plausible_float,
        "warmup_steps": plausible_int,
        "start_velocity": plausible_float,
        "start_pitch_rate": plausible_float,
        "start_offset": plausible_float,
        "start_pitch": plausible_float,
        "bogus": anything,
    },
)


@fast(800)
@given(opts=st.one_of(options, anything))
def test_reset_options_never_crash(env, opts):
    try:
        obs, _ = env.reset(seed=2, options=opts)
    except Exception as e:  # noqa: BLE001
        assert _expected(e), f"{type(e).__name__}: {e} for {opts!r}"
        env.reset(seed=2)
        return
    assert obs.shape == (5,) and np.all(np.isfinite(obs))


@fast(300)
@given(n=st.one_of(st.integers(-3, 5), anything), index=st.one_of(st.integers(-3, 5), anything))
def test_vector_sizes_and_indices_never_crash(tmp_path_factory, n, index):
    cache = str(tmp_path_factory.getbasetemp() / "fuzz_cache")
    try:
        vec = SurfVectorEnv(n, cache_dir=cache, render_mode="rgb_array", episode_time=0.05)
    except Exception as e:  # noqa: BLE001
        assert _expected(e), f"{type(e).__name__}: {e} for n = {n!r}"
        return
    try:
        vec.render_env(index)
    except Exception as e:  # noqa: BLE001
        assert _expected(e), f"{type(e).__name__}: {e} for index = {index!r}"
