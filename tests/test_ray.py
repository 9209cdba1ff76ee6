"""The Ray backend of sweeps and evaluations: a local Ray runtime of 2 CPUs started inside the
tests gives bitwise the local backend's results, and a sweep whose worker is killed completes
with every cell exactly once. Skipped without Ray (``pip install '.[ray]'``)."""

from __future__ import annotations

import json

import pytest

ray = pytest.importorskip("ray")

from baselines import sweep as sweep_mod  # noqa: E402
from baselines.backends import CRASH_ONCE_ENV, LocalBackend, RayBackend  # noqa: E402

#: Fields of a run that depend on where and when it ran, not on what it computed.
CIRCUMSTANCE = ("wall_s", "build")

GRID = dict(
    scene="surf_board_2d_stable",
    mus=(5.0, 10.0),
    thetas=(-0.07,),
    targets=(-0.3, -0.2),
    episode_time=0.02,
    progress=False,
)


def _computed(runs):
    return {k: {f: v for f, v in r.items() if f not in CIRCUMSTANCE} for k, r in runs.items()}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    crash_flag = tmp_path_factory.mktemp("ray") / "crash_once"
    backend = RayBackend("local", local_cpus=2, runtime_env={"env_vars": {CRASH_ONCE_ENV: str(crash_flag)}})
    backend.connect()
    yield backend, crash_flag
    backend.shutdown()


def test_a_sweep_on_ray_is_bitwise_the_local_sweep(cluster, tmp_path):
    backend, _ = cluster
    cache = str(tmp_path / "cache")
    local = sweep_mod.sweep(tmp_path / "local", **GRID, cache_dir=cache, backend=LocalBackend(2))
    on_ray = sweep_mod.sweep(tmp_path / "ray", **GRID, cache_dir=cache, backend=backend)
    assert len(local) == 4 and _computed(on_ray) == _computed(local)
    # the store is the same: a sweep started on Ray resumes locally without running anything
    again = sweep_mod.sweep(tmp_path / "ray", **GRID, cache_dir=cache, backend=LocalBackend(1))
    assert _computed(again) == _computed(local)


def test_a_killed_worker_is_retried_and_every_cell_lands_once(cluster, tmp_path):
    backend, crash_flag = cluster
    crash_flag.write_text("the first task to find this kills its worker")
    out = tmp_path / "sweep"
    runs = sweep_mod.sweep(out, **GRID, cache_dir=str(tmp_path / "cache"), backend=backend)
    assert not crash_flag.exists(), "no worker was killed"
    lines = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    keys = [sweep_mod.run_key(r["mu"], r["theta_tilde"], r["target_z"]) for r in lines]
    assert len(runs) == 4 and sorted(keys) == sorted(runs) and len(set(keys)) == len(keys)


@pytest.mark.parametrize("policy", ["ode", "random"])
def test_an_evaluation_on_ray_is_bitwise_the_local_one(cluster, tmp_path, policy):
    from baselines.evaluate import evaluate
    from baselines.policies import policy_spec

    backend, _ = cluster
    kw = dict(
        scene="surf_board_2d_stable",
        targets=(-0.3, -0.2),
        warmup_steps=[0, 5],
        episode_time=0.02,
        cache_dir=str(tmp_path / "cache"),
        progress=False,
    )
    local, s_local = evaluate(policy_spec(policy), **kw)
    on_ray, s_ray = evaluate(policy_spec(policy), **kw, backend=backend)
    assert len(local) == 4
    for a, b in zip(local, on_ray, strict=True):
        assert (a.target_z, a.seed, a.reason) == (b.target_z, b.seed, b.reason)
        assert a.z.tobytes() == b.z.tobytes()
    assert s_local["eps_bar_held"] == s_ray["eps_bar_held"]


@pytest.mark.slow  # a minute or more on 2 cores, most of it Ray starting actors
def test_the_ray_vec_env_is_bitwise_the_native_batch(cluster, tmp_path):
    pytest.importorskip("stable_baselines3")
    import numpy as np

    import surf_env
    from baselines.ray_vec_env import RayVecEnv

    kw = dict(scene="surf_board_2d", cache_dir=str(tmp_path / "cache"), episode_time=0.05, control_interval=5)
    native = surf_env.make_sb3_vec_env(4, **kw)
    on_ray = RayVecEnv(num_actors=2, envs_per_actor=2, address=None, **kw)
    try:
        for venv in (native, on_ray):
            venv.seed(11)
        a, b = native.reset(), on_ray.reset()
        assert a.tobytes() == b.tobytes()
        rng = np.random.default_rng(0)
        for _ in range(12):  # past the episodes' end: autoresets included
            actions = rng.uniform(-1, 1, (4, 1)).astype(np.float32)
            native.step_async(actions)
            on_ray.step_async(actions)
            (oa, ra, da, ia), (ob, rb, db, ib) = native.step_wait(), on_ray.step_wait()
            assert oa.tobytes() == ob.tobytes() and ra.tobytes() == rb.tobytes() and (da == db).all()
            assert [i.get("reason") for i in ia] == [i.get("reason") for i in ib]
        assert on_ray.get_attr("target_z") == native.get_attr("target_z")
    finally:
        on_ray.close()
        native.close()
