"""baselines.train across sittings: a run resumed from its checkpoint goes on (steps, replay
buffer, learning curve, evaluations, best model), a resume with other defining arguments is
refused, a sitting killed while writing its checkpoint leaves the previous one, and --init-from
finds the replay buffer of the model it fine-tunes.

Tiny SAC runs on the default 2D scene (~5 s each on one thread after the scene's relaxation,
which the module's cache keeps); skipped without stable-baselines3 (`pip install .[train]`).
"""

from __future__ import annotations

import csv
import json
import pickle
import shutil

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import SAC  # noqa: E402

import surf_env  # noqa: E402
from baselines import train  # noqa: E402

#: The env id of the default scene (surf_board_2d): the key of the hyperparameter entry.
ENV_ID = "surf_env/Surf2D-v0"
NUM_ENVS = 2
HYPER = f"""{ENV_ID}:
  n_envs: {NUM_ENVS}
  normalize: true
  frame_stack: 2
  control_interval: 5
  learning_starts: 50
  batch_size: 32
  buffer_size: 5000
  policy_kwargs: {{net_arch: [16, 16]}}
"""


def tiny(out, steps, *more, hyper):
    return [
        *("--algo", "sac", "--steps", str(steps), "--num-envs", str(NUM_ENVS)),
        *("--control-interval", "5", "--episode-time", "0.02", "--eval-every", "200"),
        *("--eval-episodes", "1", "--checkpoint-every", "200", "--threads", "1"),
        *("--hyperparams", str(hyper), "--out", str(out)),
        *more,
    ]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("surf_cache_resume"))


@pytest.fixture(scope="module")
def hyper(tmp_path_factory):
    path = tmp_path_factory.mktemp("hyper") / "sac.yml"
    path.write_text(HYPER)
    return path


@pytest.fixture(scope="module")
def first_sitting(cache, hyper, tmp_path_factory):
    """A run stopped by its step budget (600), checkpointed every 200 steps."""
    out = tmp_path_factory.mktemp("first") / "run"
    with pytest.MonkeyPatch.context() as m:
        m.setenv("SURF_ENV_CACHE_DIR", cache)
        run = train.main(tiny(out, 600, hyper=hyper))
    assert run["steps_trained"] == 600 and run["sittings"] == 1 and run["init_replay_buffer"] is None
    return out, run


@pytest.fixture
def env_cache(cache, monkeypatch):
    monkeypatch.setenv("SURF_ENV_CACHE_DIR", cache)


def copy_run(first_sitting, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(first_sitting[0], out)
    return out


def progress_steps(out):
    with open(out / "progress.csv", newline="") as f:
        return [int(float(r["time/total_timesteps"])) for r in csv.DictReader(f)]


def evaluations(out):
    with np.load(out / "evaluations.npz") as d:
        return d["timesteps"].tolist(), d["results"].copy()


def buffer_size(path):
    with open(path, "rb") as f:
        return pickle.load(f).size()  # rows of the batch: NUM_ENVS transitions each


def test_a_run_resumed_to_a_larger_budget_goes_on_from_its_checkpoint(
    first_sitting, tmp_path, env_cache, hyper, monkeypatch
):
    out = copy_run(first_sitting, tmp_path)
    with open(out / "resume" / "rng.pkl", "rb") as f:
        rng = pickle.load(f)
    restored = []
    real = train.set_env_rng_states
    monkeypatch.setattr(train, "set_env_rng_states", lambda env, s: restored.append(s) or real(env, s))
    first = first_sitting[1]
    steps_before = progress_steps(out)
    with open(out / "progress.csv", newline="") as f:
        rows_before = list(csv.DictReader(f))
    eval_steps_before, results_before = evaluations(out)
    best_before = (out / "best" / "best_model.zip").read_bytes()
    assert eval_steps_before == [200, 400, 600] and steps_before[-1] == 600
    assert json.loads((out / "resume" / "state.json").read_text())["num_timesteps"] == 600

    run = train.main(tiny(out, 1000, "--resume", hyper=hyper))
    assert run["steps_trained"] == 1000 and run["steps_this_run"] == 400 and run["sittings"] == 2
    # the envs' generators went on from the checkpoint's, the training env's and the evaluation's
    assert restored == [rng["train_env"], rng["eval_env"]] and len(rng["train_env"]) == NUM_ENVS
    assert run["wall_seconds_total"] >= first["wall_seconds"] + run["wall_seconds"] - 0.2
    saved = json.loads((out / "run.json").read_text())
    assert saved["sittings"] == 2 and saved["steps_trained"] == 1000
    state = json.loads((out / "resume" / "state.json").read_text())
    assert state["num_timesteps"] == 1000 and state["sittings"] == 2
    # the learning curve goes on: the first sitting's rows as they were, then the second's
    steps = progress_steps(out)
    assert steps == sorted(steps) and steps[: len(steps_before)] == steps_before
    assert steps[len(steps_before)] > 600 and steps[-1] == 1000
    with open(out / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for before, after in zip(rows_before, rows, strict=False):
        assert {k: after[k] for k in before} == before
    assert not list(out.glob("progress_sitting*.csv"))
    eval_steps, results = evaluations(out)
    assert eval_steps == [200, 400, 600, 800, 1000]
    np.testing.assert_array_equal(results[:3], results_before)
    # the best model is replaced only by a better evaluation than the first sitting's best
    improved = results[3:].mean(axis=1).max() > results_before.mean(axis=1).max()
    assert ((out / "best" / "best_model.zip").read_bytes() != best_before) == improved
    # the replay buffer carried over: all 1000 transitions, not the 400 of this sitting
    assert buffer_size(out / "replay_buffer.pkl") * NUM_ENVS == 1000
    assert buffer_size(out / "resume" / "replay_buffer.pkl") * NUM_ENVS == 1000
    assert not (out / "resume.tmp").exists() and not (out / "resume.old").exists()


def test_a_resume_with_other_defining_arguments_is_refused(first_sitting, tmp_path, env_cache, hyper, capsys):
    out = copy_run(first_sitting, tmp_path)
    state = (out / "resume" / "state.json").read_text()
    with pytest.raises(SystemExit):
        train.main(tiny(out, 1000, "--resume", "--seed", "1", hyper=hyper))
    err = capsys.readouterr().err.splitlines()[-1]  # argparse's error, after the usage
    assert err.endswith("was written by another run: --seed 1 (the run's: 0)")
    with pytest.raises(SystemExit):
        train.main(tiny(out, 1000, "--resume", "--target-range", "-0.5", "-0.3", hyper=hyper))
    assert "--target-range -0.5 -0.3 (the run's: -0.6 -0.2)" in capsys.readouterr().err
    # without --resume the checkpoint is not overwritten by a fresh run either
    with pytest.raises(SystemExit):
        train.main(tiny(out, 1000, hyper=hyper))
    assert "add --resume" in capsys.readouterr().err
    assert (out / "resume" / "state.json").read_text() == state


def test_a_sitting_killed_while_writing_a_checkpoint_leaves_the_previous_one(
    tmp_path, env_cache, hyper, monkeypatch
):
    out = tmp_path / "run"
    real = SAC.save_replay_buffer
    calls = []

    def killed_on_the_second(self, path):
        calls.append(path)
        if len(calls) == 2:  # the checkpoint at 400 steps: its model is written, then the kill
            raise RuntimeError("killed")
        real(self, path)

    with monkeypatch.context() as m:
        m.setattr(SAC, "save_replay_buffer", killed_on_the_second)
        with pytest.raises(RuntimeError, match="killed"):
            train.main(tiny(out, 600, hyper=hyper))
    assert (out / "resume.tmp" / "model.zip").exists() and not (out / "resume.tmp" / "state.json").exists()
    assert json.loads((out / "resume" / "state.json").read_text())["num_timesteps"] == 200
    # the killed sitting got past its checkpoint: an evaluation and log rows at 400
    assert evaluations(out)[0] == [200, 400] and progress_steps(out)[-1] > 200
    # and a kill between the two renames of the next write: only resume.old is complete
    (out / "resume").rename(out / "resume.old")

    run = train.main(tiny(out, 600, "--resume", hyper=hyper))
    assert run["steps_trained"] == 600 and run["sittings"] == 2 and run["steps_this_run"] == 400
    steps = progress_steps(out)
    assert steps == sorted(steps) and steps[-1] == 600
    assert evaluations(out)[0] == [200, 400, 600]  # the killed sitting's 400 redone, not doubled
    assert buffer_size(out / "replay_buffer.pkl") * NUM_ENVS == 600
    assert sorted(p.name for p in out.glob("resume*")) == ["resume"]


def test_init_from_fine_tunes_with_the_replay_buffer_it_finds(first_sitting, tmp_path, env_cache, hyper):
    src = copy_run(first_sitting, tmp_path)
    # beside the model
    run = train.main(tiny(tmp_path / "a", 200, "--init-from", str(src / "model.zip"), hyper=hyper))
    assert run["init_replay_buffer"] == str(src / "replay_buffer.pkl")
    assert run["init_normalizer"] == str(src / "vecnormalize.pkl")
    assert run["steps_trained"] == 800 and run["steps_this_run"] == 200
    assert buffer_size(tmp_path / "a" / "replay_buffer.pkl") * NUM_ENVS == 800
    assert SAC.load(tmp_path / "a" / "model.zip").learning_starts == 50  # updates go on at once
    # the best model's: its run's checkpoint, laid out for another number of envs
    (src / "replay_buffer.pkl").unlink()
    best = src / "best" / "best_model.zip"
    args = tiny(tmp_path / "b", 200, "--init-from", str(best), hyper=hyper)
    run = train.main(args[:5] + ["1"] + args[6:])  # --num-envs 1
    assert run["init_replay_buffer"] == str(src / "resume" / "replay_buffer.pkl") and run["num_envs"] == 1
    assert buffer_size(tmp_path / "b" / "replay_buffer.pkl") == 600 + 200
    # none: the old fallback, an empty buffer refilled before the updates
    shutil.rmtree(src / "resume")
    run = train.main(tiny(tmp_path / "c", 200, "--init-from", str(src / "model.zip"), hyper=hyper))
    assert run["init_replay_buffer"] is None
    assert SAC.load(tmp_path / "c" / "model.zip").learning_starts == 600 + 2000
    assert buffer_size(tmp_path / "c" / "replay_buffer.pkl") * NUM_ENVS == 200


@pytest.mark.parametrize("vec_env", ["native", "dummy"])
def test_the_env_generators_are_restored_through_the_wrappers(cache, vec_env):
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    from baselines.agents import wrap_training_env

    kw = dict(control_interval=5, episode_time=0.02, num_threads=1, cache_dir=cache)

    def make():
        if vec_env == "native":
            venv = surf_env.make_sb3_vec_env(NUM_ENVS, **kw)
        else:
            venv = DummyVecEnv([lambda: surf_env.SurfEnv(**kw)] * NUM_ENVS)
        return wrap_training_env(VecMonitor(venv), True, 2)[0]  # as train wraps it

    def first_obs(env):  # the raw (stacked) observations of a reset: Z~ and the warm-up drawn
        env.reset()
        return env.get_original_obs()

    a, b, c = make(), make(), make()
    a.seed(3)
    first_obs(a)
    states = train.env_rng_states(a)
    expected = first_obs(a)
    b.seed(99)  # pending: the restored states must win over it
    train.set_env_rng_states(b, states)
    np.testing.assert_array_equal(first_obs(b), expected)
    c.seed(99)
    assert not np.array_equal(first_obs(c), expected)
    assert train.env_rng_states(b) == train.env_rng_states(a)
    for env in (a, b, c):
        env.close()
