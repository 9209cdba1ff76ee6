"""The RLlib example (``baselines.rllib_example``): PPO on RLlib's new API stack trains a few
iterations on a local Ray runtime of 2 CPUs, with the env built inside a remote EnvRunner by the
registered creator. Skipped without RLlib (``pip install '.[rllib]'``)."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("ray.rllib")

from baselines import rllib_example  # noqa: E402


@pytest.mark.slow  # a minute or more on 2 cores, most of it Ray starting actors
def test_rllib_ppo_trains_on_a_remote_env_runner(tmp_path):
    args = rllib_example.parser().parse_args(
        [
            "--iterations",
            "2",
            "--batch",
            "100",
            "--epochs",
            "1",
            "--episode-time",
            "0.5",
            "--env-runners",
            "1",
            "--out",
            str(tmp_path / "checkpoint"),
        ]
    )
    rows = rllib_example.train(args)
    assert [r["iteration"] for r in rows] == [1, 2]
    # the env steps were sampled by the remote runner, batch by batch
    assert [r["env_steps"] for r in rows] == [100.0, 200.0]
    # 50 actions per episode: every iteration ends episodes, whose returns are finite and negative
    assert all(math.isfinite(r["episode_return_mean"]) and r["episode_return_mean"] < 0 for r in rows)
    assert any((tmp_path / "checkpoint").iterdir())


def test_the_creator_builds_the_registered_envs_scene():
    env = rllib_example.make_env(
        {"env_id": "surf_env/SheetWave2D-v0", "episode_time": None, "num_threads": 1}
    )
    try:
        assert env.settings.scene == "sheet_wave_2d" and env.settings.num_threads == 1
    finally:
        env.close()
