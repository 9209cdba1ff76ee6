"""Trains PPO, SAC or TQC (stable-baselines3, sb3-contrib) on a board scene through the native
vector env.

    python -m baselines.train --algo sac --env surf_env/SheetWave2D-v0 --minutes 120 --out out/sac

Hyperparameters come from ``baselines/hyperparams/<algo>.yml`` (rl-zoo3 convention, the entry
of the env id; ``--hyperparams FILE`` for another file); the flags below override them. The
observations pass VecNormalize (``normalize``) and VecFrameStack (``frame_stack``) as the entry
says, and ``baselines.evaluate`` replays the same pipeline.

Writes to --out: ``model.zip`` (final), ``vecnormalize.pkl`` (the normalisation statistics),
``replay_buffer.pkl`` (SAC, TQC), ``resume/`` (below), ``checkpoints/``,
``best/best_model.zip`` and ``evaluations.npz`` (EvalCallback), ``progress.csv`` (SB3's CSV
log) and TensorBoard event files (``tensorboard --logdir OUT``), ``learning_curve.png``, and
``run.json`` (algorithm, hyperparameters, pipeline, seed, control interval, scene, steps
trained, sittings, wall time, versions: ``baselines.evaluate`` reads it). Training stops at
--steps or after --minutes of wall time, whichever comes first.

--vec-env native (the default) is the native batch (``surf_env.make_sb3_vec_env``: all envs
stepped in one Rust call; a finished env is reset alone, the others are not stepped); --vec-env
dummy is SB3's DummyVecEnv over ``SurfEnv`` copies (the same trajectories, one env at a time).
Run two trainings at once to use both cores.

Resumable: every --checkpoint-every env steps and at the end, ``OUT/resume/`` gets the model,
the SAC/TQC replay buffer, the normalisation statistics, the random states (every env's
generator, the evaluation env's, python / numpy / torch / the action space's) and
``state.json`` (steps, wall time and sittings so far, the arguments that define the run),
written into ``resume.tmp/`` and then renamed, so that a sitting killed while writing leaves
the previous checkpoint whole. ``--resume`` continues from it: ``--steps`` stays the run's
total, ``--minutes`` is this sitting's budget, ``progress.csv`` and ``evaluations.npz`` go on
from the checkpoint's rows and the best model is replaced only by a better one. The arguments
that define the run (``DEFINING``) must be the stored ones. The episodes in flight at the
checkpoint are not continued (their flow lives in Rust and is not saved): the envs start new
episodes, drawn from the saved generators. Without --resume an existing checkpoint is an
error (a fresh run would overwrite the run's files).

``--init-from MODEL.zip`` fine-tunes a saved model (e.g. a 2D policy in 3D) with its replay
buffer (``replay_buffer.pkl`` beside it, else in its run folder's checkpoint; every SAC/TQC
run saves one beside ``model.zip``) and its normalisation statistics when found.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import pickle
import random
import shutil
import time
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .profiles import add_profile_argument, profile_in_force
from .start_kick import add_kick_args, kick_kwargs, start_kick_of

DEFAULT_SCENE = "surf_board_2d"
#: The progress bar's resolution (per mille of the budget).
BAR_UNITS = 1000
#: The resume checkpoint's folder in --out, and the files in it.
RESUME_DIR = "resume"
STATE_FILE = "state.json"
RNG_FILE = "rng.pkl"
REPLAY_BUFFER_FILE = "replay_buffer.pkl"
#: What a resumed sitting must share with the run (the resolved values): key, flag.
DEFINING = (
    ("algo", "--algo"),
    ("env_id", "--env"),
    ("scene", "--scene"),
    ("profile", "--profile"),
    ("controller", "--controller"),
    ("t_range", "--t-range"),
    ("mu", "--mu"),
    ("theta_tilde", "--theta-tilde"),
    ("seed", "--seed"),
    ("num_envs", "--num-envs"),
    ("control_interval", "--control-interval"),
    ("normalize", "--normalize"),
    ("frame_stack", "--frame-stack"),
    ("episode_time", "--episode-time"),
    ("target_range", "--target-range"),
    ("start_velocity", "--start-velocity"),
    ("start_pitch_rate", "--start-pitch-rate"),
    ("start_offset", "--start-offset"),
    ("start_pitch", "--start-pitch"),
    ("gamma", "--gamma"),
    ("charge_discount", "--charge-discount"),
    ("vec_env", "--vec-env"),
    ("eval_episodes", "--eval-episodes"),  # evaluations.npz holds one row length
)


def budget_fraction(steps: int, max_steps: int, elapsed: float, seconds: float) -> float:
    """How much of the training budget is used: training stops at --steps or after --minutes,
    whichever comes first, so the larger of the two fractions (at most 1)."""
    return min(max(steps / max_steps, elapsed / seconds), 1.0)


# -- the resume checkpoint ---------------------------------------------------------------------


def find_checkpoint(out: Path) -> Path | None:
    """The run's last complete checkpoint: ``OUT/resume/``, else ``OUT/resume.old/`` (a sitting
    killed between the two renames of ``write_checkpoint``); ``resume.tmp/`` is never read."""
    for folder in (out / RESUME_DIR, out / f"{RESUME_DIR}.old"):
        if (folder / STATE_FILE).is_file():
            return folder
    return None


def write_checkpoint(out: Path, fill: Callable[[Path], None]) -> Path:
    """Writes a checkpoint atomically: ``fill`` writes the files into ``resume.tmp/`` (its
    state.json last), which then replaces ``resume/`` by two renames (the old one is kept as
    ``resume.old/`` between them and removed after)."""
    final, tmp, old = out / RESUME_DIR, out / f"{RESUME_DIR}.tmp", out / f"{RESUME_DIR}.old"
    if tmp.exists():  # a write that did not finish
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    fill(tmp)
    if final.exists():
        if old.exists():
            shutil.rmtree(old)
        final.rename(old)
    tmp.rename(final)
    if old.exists():
        shutil.rmtree(old)
    return final


def _base_vec_env(venv: Any) -> Any:
    """The VecEnv below the VecMonitor / VecFrameStack / VecNormalize wrappers."""
    while hasattr(venv, "venv"):
        venv = venv.venv
    return venv


def _generators(venv: Any) -> list[np.random.Generator]:
    base = _base_vec_env(venv)
    if hasattr(base, "_batch"):  # the native batch: one generator per env
        return list(base._require().rngs)
    return [e.unwrapped.np_random for e in base.envs]  # DummyVecEnv over SurfEnv copies


def env_rng_states(venv: Any) -> list[dict[str, Any]]:
    """The numpy bit-generator state of every env of ``venv`` (native batch or DummyVecEnv)."""
    return [g.bit_generator.state for g in _generators(venv)]


def _generator(state: dict[str, Any]) -> np.random.Generator:
    bits = getattr(np.random, state["bit_generator"])()
    bits.state = state
    return np.random.Generator(bits)


def set_env_rng_states(venv: Any, states: list[dict[str, Any]]) -> None:
    """Gives every env of ``venv`` the generator state of ``states`` and drops a pending
    ``venv.seed()`` (which would replace them at the next reset)."""
    base = _base_vec_env(venv)
    if len(states) != base.num_envs:
        raise ValueError(f"{len(states)} generator states for {base.num_envs} envs")
    if hasattr(base, "_batch"):
        base._require().rngs[:] = [_generator(s) for s in states]
    else:
        for e, s in zip(base.envs, states, strict=True):
            e.unwrapped.np_random = _generator(s)
    base._reset_seeds()


def _process_rng_state(model: Any) -> dict[str, Any]:
    import torch

    return {
        "python": random.getstate(),
        "numpy": np.random.get_state(),
        "torch": torch.get_rng_state(),
        "action_space": model.action_space.np_random.bit_generator.state,
    }


def _set_process_rng_state(model: Any, state: dict[str, Any]) -> None:
    import torch

    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])
    model.action_space.np_random.bit_generator.state = state["action_space"]


def read_progress(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The columns and rows of an SB3 ``progress.csv`` (none if the file is missing)."""
    if not path.is_file():
        return [], []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def merge_progress(*parts: tuple[list[str], list[dict[str, str]]]) -> tuple[list[str], list[dict[str, str]]]:
    """The rows of several logs one after the other, over the union of their columns."""
    fields: list[str] = []
    rows: list[dict[str, str]] = []
    for names, part in parts:
        fields += [n for n in names if n not in fields]
        rows += part
    return fields, rows


def write_progress(path: Path, table: tuple[list[str], list[dict[str, str]]]) -> None:
    """Writes a log (``merge_progress``) into ``path`` through a temporary file and a rename."""
    fields, rows = table
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="", lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def eval_history(paths: list[Path], upto: int) -> tuple[list[int], list[list[float]], list[list[int]], float]:
    """The evaluations up to step ``upto`` (those after it belong to a sitting's steps past its
    last checkpoint, trained again) from the first readable ``evaluations.npz`` of ``paths``,
    and the best mean return of all its evaluations (the one ``best/`` holds)."""
    for path in paths:
        try:
            with np.load(path) as d:
                steps, results, lengths = d["timesteps"], d["results"], d["ep_lengths"]
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            continue
        keep = steps <= upto
        best = float(results.mean(axis=1).max()) if len(steps) else -np.inf
        return (
            [int(t) for t in steps[keep]],
            results[keep].tolist(),
            lengths[keep].tolist(),
            best,
        )
    return [], [], [], -np.inf


def _run_folders(model_path: Path) -> list[Path]:
    """The folder of a saved model and, for ``best/`` and ``checkpoints/``, its run's."""
    here = model_path.parent
    return [here, here.parent] if here.name in ("best", "checkpoints") else [here]


def find_replay_buffer(model_path: Path) -> Path | None:
    """``replay_buffer.pkl`` beside a saved model, else in its run's checkpoint."""
    for folder in _run_folders(model_path):
        for candidate in (
            folder / REPLAY_BUFFER_FILE,
            (find_checkpoint(folder) or folder) / REPLAY_BUFFER_FILE,
        ):
            if candidate.is_file():
                return candidate
    return None


def find_normalizer(model_path: Path) -> Path | None:
    """The normalisation statistics a saved model was trained with (``vecnormalize.pkl``
    beside it, else in its run folder), as ``agents.ObservationPipeline`` looks for them."""
    from .agents import VECNORMALIZE_FILE

    for folder in _run_folders(model_path):
        if (folder / VECNORMALIZE_FILE).is_file():
            return folder / VECNORMALIZE_FILE
    return None


def load_normalizer_stats(norm: Any, path: Path) -> None:
    """Gives the VecNormalize layer ``norm`` the statistics saved in ``path``."""
    with open(path, "rb") as f:
        saved = pickle.load(f)
    if saved.obs_rms.mean.shape != norm.obs_rms.mean.shape:
        raise ValueError(
            f"{path} normalises observations of shape {saved.obs_rms.mean.shape}, "
            f"this run's are {norm.obs_rms.mean.shape}"
        )
    norm.obs_rms, norm.ret_rms = saved.obs_rms, saved.ret_rms


def rebatch_replay_buffer(buffer: Any, num_envs: int) -> Any:
    """The transitions of an SB3 ``ReplayBuffer`` laid out for ``num_envs`` envs (the buffer is
    stored per step of the batch), oldest first, the capacity in transitions kept; the oldest
    few are dropped if they do not fill a row."""
    if buffer.n_envs == num_envs:
        return buffer
    if buffer.optimize_memory_usage:
        raise ValueError("an optimize_memory_usage buffer keeps the next observations in place")
    order = np.arange(buffer.size())
    if buffer.full:
        order = np.concatenate([np.arange(buffer.pos, buffer.buffer_size), np.arange(buffer.pos)])
    new = type(buffer)(
        buffer.buffer_size * buffer.n_envs,
        buffer.observation_space,
        buffer.action_space,
        device=buffer.device,
        n_envs=num_envs,
        optimize_memory_usage=False,
        handle_timeout_termination=buffer.handle_timeout_termination,
    )
    rows = len(order) * buffer.n_envs // num_envs
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        old = getattr(buffer, name)[order]
        flat = old.reshape(-1, *old.shape[2:])[len(order) * buffer.n_envs - rows * num_envs :]
        getattr(new, name)[:rows] = flat.reshape(rows, num_envs, *old.shape[2:])
    new.full = rows == new.buffer_size
    new.pos = 0 if new.full else rows
    return new


def _callbacks(
    args: argparse.Namespace,
    out: Path,
    eval_env: Any,
    num_envs: int,
    norm: Any | None,
    run_start: int,
    history: tuple[list[int], list[list[float]], list[list[int]], float] | None,
    calls_done: int,
    checkpoint: Callable[[Any], None],
) -> list[Any]:
    """The callbacks of a sitting: the wall-clock budget, the progress bar, SB3's model
    checkpoints, the evaluations (with the history of the earlier sittings when resuming),
    and the resume checkpoint (``checkpoint(eval_callback)``, after the evaluation of a step).
    ``run_start`` is the step count at the run's first sitting (that of --init-from's model),
    ``calls_done`` the batch steps of the earlier sittings (the cadence goes on)."""
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
    from tqdm import tqdm

    from .agents import VECNORMALIZE_FILE

    class WallClockBudget(BaseCallback):
        """Stops training after `seconds` of wall time (the budget on a shared machine)."""

        def __init__(self, seconds: float):
            super().__init__()
            self.seconds = seconds
            self.start = time.perf_counter()

        def _on_step(self) -> bool:
            return time.perf_counter() - self.start < self.seconds

    class TqdmBar(BaseCallback):
        """A tqdm progress bar over the budget that ends training first, --steps (of the run,
        all sittings) or --minutes (of this sitting) (``budget_fraction``), so that it reaches
        100 % when training stops (SB3's own bar needs `rich` and counts steps only)."""

        def __init__(self, max_steps: int, seconds: float):
            super().__init__()
            self.max_steps, self.seconds = max_steps, seconds
            self.start = time.perf_counter()
            self.bar: Any = None

        def _on_training_start(self) -> None:
            self.start = time.perf_counter()
            self.bar = tqdm(
                total=BAR_UNITS,
                desc=f"{args.algo} training",
                mininterval=2.0,
                bar_format="{l_bar}{bar}| [{elapsed}<{remaining}{postfix}]",
            )

        def _on_step(self) -> bool:
            steps = self.num_timesteps - run_start
            f = budget_fraction(steps, self.max_steps, time.perf_counter() - self.start, self.seconds)
            self.bar.update(round(f * BAR_UNITS) - self.bar.n)
            self.bar.set_postfix_str(f"{steps} steps", refresh=False)
            return True

        def _on_training_end(self) -> None:
            # Training ends when one budget does: the bar ends full.
            self.bar.update(BAR_UNITS - self.bar.n)
            self.bar.close()

    class SaveNormalizerOnBest(BaseCallback):
        """Saves the normalisation statistics beside ``best/best_model.zip`` when it is written:
        the ones that evaluation ran with, not the final ones of ``vecnormalize.pkl``."""

        def _on_step(self) -> bool:
            norm.save(str(out / "best" / VECNORMALIZE_FILE))
            return True

    class ResumeCheckpoint(BaseCallback):
        """Writes the resume checkpoint once the run's step count has passed a multiple of
        --checkpoint-every, at the start of the next rollout: there the last step's transition
        is in the replay buffer and its updates are done (SAC, TQC), or the rollout buffer is
        empty (PPO), so the checkpoint is the state of the algorithm between two steps."""

        def __init__(self, every: int):
            super().__init__()
            self.every = every
            self.last = 0

        def _on_training_start(self) -> None:
            self.last = (self.model.num_timesteps - run_start) // self.every

        def _on_rollout_start(self) -> None:
            done = self.model.num_timesteps - run_start
            if done // self.every > self.last and done < args.steps:  # the end's is written after
                self.last = done // self.every
                checkpoint(evaluation)

        def _on_step(self) -> bool:
            return True

    # SB3 counts callback frequencies in calls, one per step of the whole batch.
    every = max(args.eval_every // num_envs, 1)
    evaluation = EvalCallback(
        eval_env,
        n_eval_episodes=args.eval_episodes,
        eval_freq=every,
        log_path=str(out),
        best_model_save_path=str(out / "best"),
        callback_on_new_best=None if norm is None else SaveNormalizerOnBest(),
        deterministic=True,
        verbose=0,
    )
    saves = CheckpointCallback(max(args.checkpoint_every // num_envs, 1), str(out / "checkpoints"), "model")
    if history is not None:  # a resumed sitting: the evaluations so far, the cadence of the run
        (
            evaluation.evaluations_timesteps,
            evaluation.evaluations_results,
            evaluation.evaluations_length,
            evaluation.best_mean_reward,
        ) = history
        evaluation.n_calls = saves.n_calls = calls_done
    return [
        WallClockBudget(args.minutes * 60.0),
        TqdmBar(args.steps, args.minutes * 60.0),
        saves,
        evaluation,
        ResumeCheckpoint(args.checkpoint_every),
    ]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--algo", choices=("ppo", "sac", "tqc"), required=True)
    ap.add_argument(
        "--env",
        default=None,
        help="a registered env id (surf_env.ENV_SCENES); sets --scene and the hyperparameters",
    )
    ap.add_argument(
        "--hyperparams", type=Path, default=None, help="YAML file (default hyperparams/<algo>.yml)"
    )
    ap.add_argument(
        "--normalize",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="VecNormalize the observations",
    )
    ap.add_argument("--frame-stack", type=int, default=None, help="stack the last k observations")
    ap.add_argument("--steps", type=int, default=1_000_000, help="environment steps (upper bound)")
    ap.add_argument("--minutes", type=float, default=15.0, help="wall-time budget")
    ap.add_argument("--num-envs", type=int, default=None, help="envs in the batch (default: hyperparams, 8)")
    ap.add_argument(
        "--control-interval", type=int, default=None, help="SPH steps per action (default: hyperparams, 20)"
    )
    ap.add_argument(
        "--episode-time", type=float, default=None, help="seconds of control (default: the scene's)"
    )
    ap.add_argument("--scene", default=None, help=f"a scene (default: the --env's, else {DEFAULT_SCENE})")
    ap.add_argument(
        "--controller",
        choices=("external", "ode_residual"),
        default="external",
        help="external: the action is T; ode_residual: the action is added to the paper's "
        "controller's T (a = 0 is the paper's law; see surf_env.SurfEnv)",
    )
    ap.add_argument(
        "--t-range", type=float, nargs=2, default=None, help="the action's range (default: the controller's)"
    )
    ap.add_argument("--mu", type=float, default=None, help="ode_residual's mu (default: the scene's)")
    ap.add_argument(
        "--theta-tilde", type=float, default=None, help="ode_residual's theta~ (default: the scene's)"
    )
    ap.add_argument(
        "--target-range",
        type=float,
        nargs=2,
        default=(-0.6, -0.2),
        help="Z~ is drawn uniformly from this range at every reset (default: the paper's targets' span)",
    )
    add_kick_args(ap, "reset")
    ap.add_argument(
        "--gamma", type=float, default=None, help="discount per action (default: hyperparams, 0.99)"
    )
    ap.add_argument(
        "--charge-discount",
        type=float,
        default=None,
        help="discount of the early-end charge (default: gamma; 1: the undiscounted rule of earlier builds)",
    )
    ap.add_argument(
        "--log-std-init", type=float, default=0.0, help="PPO: the initial log std of the Gaussian policy"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=None, help="Rust threads (default: all cores)")
    ap.add_argument("--vec-env", choices=("dummy", "native"), default="native", help="see the module doc")
    ap.add_argument("--eval-every", type=int, default=20_000, help="environment steps between evaluations")
    ap.add_argument("--eval-episodes", type=int, default=4)
    ap.add_argument("--checkpoint-every", type=int, default=50_000)
    ap.add_argument(
        "--init-from",
        type=Path,
        default=None,
        help="fine-tune a saved model (.zip of the same --algo), with the replay buffer and the "
        "normalisation statistics found beside it (see the module doc); --steps are this run's",
    )
    ap.add_argument(
        "--resume",
        action="store_true",
        help=f"continue the run of --out from its checkpoint ({RESUME_DIR}/; a fresh run if there is "
        "none): the same defining arguments, --steps the run's total, --minutes this sitting's",
    )
    add_profile_argument(ap)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    for name in ("steps", "eval_every", "eval_episodes", "checkpoint_every"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if not args.minutes > 0:
        ap.error(f"--minutes must be > 0, got {args.minutes}")
    if not args.target_range[0] <= args.target_range[1]:
        ap.error(f"--target-range must be low <= high, got {args.target_range}")
    law = {k: v for k, v in (("mu", args.mu), ("theta_tilde", args.theta_tilde)) if v is not None}
    if law and args.controller != "ode_residual":
        ap.error("--mu / --theta-tilde set the ODE law of --controller ode_residual")

    import torch

    torch.set_num_threads(1)  # the SPH step owns the cores; torch's own pool would fight it
    import stable_baselines3
    from stable_baselines3.common.logger import CSVOutputFormat, Logger, make_output_format
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    import surf_env

    from .agents import VECNORMALIZE_FILE, algorithm_class, load_hyperparams, wrap_training_env
    from .plots import plot_learning_curve
    from .policies import control_overrides

    scenes_of = dict(surf_env.ENV_SCENES)
    scenes_of.update({i: surf_env.ENV_SCENES[of] for i, of in surf_env.PAPER_SCHEME_IDS.items()})
    if args.env is not None and args.env not in scenes_of:
        ap.error(f"--env must be one of {sorted(scenes_of)}, got {args.env!r}")
    if args.env in surf_env.PAPER_SCHEME_IDS:
        if args.profile not in (None, "paper"):
            ap.error(f"--env {args.env} runs the paper's scheme; --profile {args.profile} contradicts it")
        args.profile = "paper"
    scene = args.scene or (scenes_of[args.env] if args.env else DEFAULT_SCENE)
    env_id = args.env or next((i for i, sc in scenes_of.items() if sc == scene), scene)
    try:
        cls = algorithm_class(args.algo)
        hyper = load_hyperparams(args.algo, env_id, args.hyperparams)
    except ValueError as e:
        ap.error(str(e))
    if not hyper:
        source = args.hyperparams or f"hyperparams/{args.algo}.yml"
        print(f"note: {source} has no entry for {env_id}: SB3's defaults")
    pick = {k: hyper.pop(k) for k in ("n_envs", "control_interval", "normalize", "frame_stack") if k in hyper}
    num_envs = int(pick.get("n_envs", 8)) if args.num_envs is None else args.num_envs
    control_interval = (
        int(pick.get("control_interval", 20)) if args.control_interval is None else args.control_interval
    )
    normalize = bool(pick.get("normalize", False)) if args.normalize is None else args.normalize
    frame_stack = int(pick.get("frame_stack", 1)) if args.frame_stack is None else args.frame_stack
    if args.gamma is not None:
        hyper["gamma"] = args.gamma
    gamma = float(hyper.setdefault("gamma", 0.99))
    if args.algo == "ppo" and args.log_std_init != 0.0:
        hyper.setdefault("policy_kwargs", {})["log_std_init"] = args.log_std_init
    for name, value in (
        ("num_envs", num_envs),
        ("control_interval", control_interval),
        ("frame_stack", frame_stack),
    ):
        if value < 1:
            ap.error(f"{name} must be >= 1, got {value}")
    if not 0.0 < gamma <= 1.0:
        ap.error(f"gamma must be in (0, 1], got {gamma}")

    t_range = None if args.t_range is None else list(args.t_range)
    charge_discount = gamma if args.charge_discount is None else args.charge_discount
    defining = {
        "algo": args.algo,
        "env_id": env_id,
        "scene": scene,
        "profile": profile_in_force(scene, args.profile),
        "controller": args.controller,
        "t_range": t_range,
        "mu": args.mu,
        "theta_tilde": args.theta_tilde,
        "seed": args.seed,
        "num_envs": num_envs,
        "control_interval": control_interval,
        "normalize": normalize,
        "frame_stack": frame_stack,
        "episode_time": args.episode_time,
        "target_range": list(args.target_range),
        "start_velocity": args.start_velocity,
        "start_pitch_rate": args.start_pitch_rate,
        "start_offset": args.start_offset,
        "start_pitch": args.start_pitch,
        "gamma": gamma,
        "charge_discount": charge_discount,
        "vec_env": args.vec_env,
        "eval_episodes": args.eval_episodes,
    }
    checkpoint = find_checkpoint(args.out)
    state: dict[str, Any] | None = None
    if checkpoint is not None and not args.resume:
        ap.error(
            f"{checkpoint} holds a checkpoint of a run of --out {args.out}: add --resume to continue it, "
            f"or remove {args.out / RESUME_DIR} (or pick another --out) for a fresh run"
        )
    if args.resume and checkpoint is None:
        print(f"note: --resume: no checkpoint in {args.out / RESUME_DIR}: a fresh run starts")
    if args.resume and checkpoint is not None:
        state = json.loads((checkpoint / STATE_FILE).read_text())
        stored = state["defining"]
        flags = dict(DEFINING)
        differ = [
            f"{flags[k]} {_shown(v)} (the run's: {_shown(stored.get(k))})"
            for k, v in json.loads(json.dumps(defining)).items()
            if stored.get(k) != v
        ]
        was = state.get("init_from")
        if args.init_from is not None and (was is None or args.init_from.resolve() != Path(was).resolve()):
            differ.append(f"--init-from {args.init_from} (the run's: {state.get('init_from')})")
        if differ:
            ap.error(f"--resume: {checkpoint / STATE_FILE} was written by another run: " + "; ".join(differ))

    args.out.mkdir(parents=True, exist_ok=True)
    env_kw = dict(
        scene=scene,
        controller=args.controller,
        t_range=args.t_range,
        target_z_range=tuple(args.target_range),
        overrides=control_overrides(**law),
        profile=args.profile,
        control_interval=control_interval,
        episode_time=args.episode_time,
        num_threads=args.threads,
        # the early-end charge is the return of staying, at the agent's gamma (1: undiscounted)
        discount=charge_discount,
        **kick_kwargs(args),
    )
    if args.vec_env == "native":
        venv = VecMonitor(surf_env.make_sb3_vec_env(num_envs, **env_kw))
    else:
        venv = VecMonitor(DummyVecEnv([lambda: surf_env.SurfEnv(**env_kw)] * num_envs))
    venv.seed(args.seed)
    env, norm = wrap_training_env(venv, normalize, frame_stack)
    eval_venv = VecMonitor(DummyVecEnv([lambda: surf_env.SurfEnv(**env_kw)]))
    eval_venv.seed(args.seed + 10_000)
    # EvalCallback copies the training statistics into this frozen VecNormalize before each evaluation
    eval_env, _ = wrap_training_env(eval_venv, normalize, frame_stack, training=False)
    off_policy = args.algo in ("sac", "tqc")
    init_buffer: str | None = None
    init_normalizer: str | None = None
    parent_wall = 0.0
    if state is not None:  # a resumed sitting: everything from the checkpoint
        model = cls.load(str(checkpoint / "model.zip"), env=env, device="cpu")
        if off_policy:
            model.load_replay_buffer(str(checkpoint / REPLAY_BUFFER_FILE))
        if norm is not None:
            load_normalizer_stats(norm, checkpoint / VECNORMALIZE_FILE)
        with open(checkpoint / RNG_FILE, "rb") as f:
            rng = pickle.load(f)
        # after the load, which seeds the processes and the env (pending) from the model's seed
        set_env_rng_states(env, rng["train_env"])
        set_env_rng_states(eval_env, rng["eval_env"])
        _set_process_rng_state(model, rng["process"])
        hyper = state["hyperparameters"]
        init_buffer, init_normalizer = state.get("init_replay_buffer"), state.get("init_normalizer")
        parent_wall = float(state.get("wall_seconds_parent", 0.0))
        run_start = int(state["run_start_timesteps"])
        print(
            f"resuming {args.out} at {state['num_timesteps']} steps (sitting {state['sittings'] + 1}; "
            "the episodes in flight at the checkpoint start afresh)"
        )
    elif args.init_from is not None:
        if not args.init_from.exists():
            ap.error(f"--init-from {args.init_from}: no such model file")
        model = cls.load(str(args.init_from), env=env, device="cpu")
        hyper = {"init_from": str(args.init_from)}
        if off_policy:
            empty = model.replay_buffer  # the loaded model's, of its size
            found = find_replay_buffer(args.init_from)
            if found is not None:
                try:
                    model.load_replay_buffer(str(found))
                    buffer = rebatch_replay_buffer(model.replay_buffer, num_envs)
                    if buffer.obs_shape != model.observation_space.shape:
                        raise ValueError(f"its observations have the shape {buffer.obs_shape}")
                    model.replay_buffer, init_buffer = buffer, str(found)
                except ValueError as e:
                    print(f"note: the replay buffer {found} does not fit this run ({e}): not used")
                    model.replay_buffer = empty
            if init_buffer is None:  # refill the empty buffer before the updates resume
                model.learning_starts = int(model.num_timesteps) + 2_000
                print(f"note: no replay buffer for {args.init_from}: updates resume after 2000 steps")
        if norm is not None and (stats := find_normalizer(args.init_from)) is not None:
            load_normalizer_stats(norm, stats)
            init_normalizer = str(stats)
        parent = args.init_from.parent / "run.json"
        if parent.exists():  # the wall time of the whole training, all runs
            before = json.loads(parent.read_text())
            parent_wall = float(before.get("wall_seconds_total", before["wall_seconds"]))
        run_start = int(model.num_timesteps)
    else:
        model = cls("MlpPolicy", env, seed=args.seed, device="cpu", verbose=0, **hyper)
        run_start = 0
    sitting = 1 if state is None else int(state["sittings"]) + 1
    # the model the run started from (kept by its sittings)
    init_from = state.get("init_from") if state is not None else args.init_from and str(args.init_from)
    wall_before = 0.0 if state is None else float(state["wall_seconds"])
    start_steps = int(model.num_timesteps)
    formats = []
    try:
        import tensorboard  # noqa: F401

        formats.append(make_output_format("tensorboard", str(args.out)))
    except ImportError:
        pass
    # A resumed sitting logs into progress_sitting<k>.csv; the run's progress.csv is rewritten
    # at the end from the checkpoint's rows (those up to its step) and this sitting's.
    live_csv = args.out / ("progress.csv" if state is None else f"progress_sitting{sitting}.csv")
    earlier = ([], []) if state is None else read_progress(checkpoint / "progress.csv")
    logger = Logger(str(args.out), [CSVOutputFormat(str(live_csv)), *formats])
    model.set_logger(logger)
    history = None
    if state is not None:
        npz = "evaluations.npz"
        history = eval_history([args.out / npz, checkpoint / npz], start_steps)
        best = state.get("best_mean_reward")
        history = (*history[:3], max(history[3], -np.inf if best is None else best))
    started = time.perf_counter()

    def save_checkpoint(evaluation: Any) -> None:
        best = evaluation.best_mean_reward

        def fill(folder: Path) -> None:
            model.save(str(folder / "model.zip"))
            if off_policy:
                model.save_replay_buffer(str(folder / REPLAY_BUFFER_FILE))
            if norm is not None:
                norm.save(str(folder / VECNORMALIZE_FILE))
            with open(folder / RNG_FILE, "wb") as f:
                rng = {
                    "train_env": env_rng_states(env),
                    "eval_env": env_rng_states(eval_env),
                    "process": _process_rng_state(model),
                }
                pickle.dump(rng, f, protocol=pickle.HIGHEST_PROTOCOL)
            write_progress(folder / "progress.csv", merge_progress(earlier, read_progress(live_csv)))
            if evaluation.evaluations_timesteps:
                np.savez(
                    folder / "evaluations.npz",
                    timesteps=evaluation.evaluations_timesteps,
                    results=evaluation.evaluations_results,
                    ep_lengths=evaluation.evaluations_length,
                )
            record = {
                "num_timesteps": int(model.num_timesteps),
                "run_start_timesteps": run_start,
                "wall_seconds": round(wall_before + time.perf_counter() - started, 1),
                "wall_seconds_parent": parent_wall,
                "sittings": sitting,
                "best_mean_reward": None if not np.isfinite(best) else float(best),
                "defining": defining,
                "hyperparameters": hyper,
                "init_from": init_from,
                "init_replay_buffer": init_buffer,
                "init_normalizer": init_normalizer,
                "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
                "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            }
            (folder / STATE_FILE).write_text(json.dumps(record, indent=2) + "\n")  # last: complete

        write_checkpoint(args.out, fill)

    callbacks = _callbacks(
        args,
        args.out,
        eval_env,
        num_envs,
        norm,
        run_start,
        history,
        (start_steps - run_start) // num_envs,
        save_checkpoint,
    )
    evaluation = next(c for c in callbacks if hasattr(c, "evaluations_timesteps"))
    remaining = run_start + args.steps - start_steps
    if remaining > 0:
        # a loaded model keeps its step count: SB3 trains `remaining` more steps
        model.learn(remaining, callback=callbacks, reset_num_timesteps=start_steps == 0)
    else:
        print(f"note: the run has {start_steps} steps, --steps {args.steps} of it are done: nothing to train")
    wall = time.perf_counter() - started
    model.save(str(args.out / "model.zip"))
    if norm is not None:
        norm.save(str(args.out / VECNORMALIZE_FILE))
    save_checkpoint(evaluation)  # the run's end: a later --resume to a larger --steps goes on from here
    if off_policy:  # for a later --init-from; the checkpoint's copy, linked
        _link_or_copy(args.out / RESUME_DIR / REPLAY_BUFFER_FILE, args.out / REPLAY_BUFFER_FILE)
    model.logger.close()
    if state is not None:  # progress.csv: all sittings' rows in step order
        write_progress(args.out / "progress.csv", merge_progress(earlier, read_progress(live_csv)))
        for leftover in args.out.glob("progress_sitting*.csv"):
            leftover.unlink()
    wall_total = parent_wall + wall_before + wall
    run = {
        "algo": args.algo,
        "label": args.algo,
        "seed": args.seed,
        "eval_seed": args.seed + 10_000,
        "scene": scene,
        "env_id": env_id,
        "profile": defining["profile"],
        "controller": args.controller,
        "t_range": list(eval_env.get_attr("settings")[0].t_range),  # what the env resolved
        "law": law,
        "target_range": list(args.target_range),
        "control_interval": control_interval,
        "episode_time": args.episode_time,
        "num_envs": num_envs,
        "charge_discount": charge_discount,
        "normalize": normalize,
        "frame_stack": frame_stack,
        "start_kick": start_kick_of(args),
        "vec_env": args.vec_env,
        "steps_trained": int(model.num_timesteps),  # in all, with those of --init-from
        "steps_this_run": int(model.num_timesteps) - start_steps,  # this sitting's
        "step_budget": args.steps,
        "minutes_budget": args.minutes,
        "sittings": sitting,
        "wall_seconds": round(wall, 1),  # this sitting's
        "wall_seconds_total": round(wall_total, 1),  # all sittings, with --init-from's run
        "init_replay_buffer": init_buffer,
        "init_normalizer": init_normalizer,
        "hyperparameters": hyper,
        "versions": {
            "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__,
            "surf_env": surf_env.__version__,
            "numpy": np.__version__,
        },
    }
    (args.out / "run.json").write_text(json.dumps(run, indent=2) + "\n")
    if (args.out / "best" / "best_model.zip").exists():  # an evaluation ran: its best model is loadable too
        best = dict(run, label=f"{args.algo} (best eval)")
        (args.out / "best" / "run.json").write_text(json.dumps(best, indent=2) + "\n")
    curve = plot_learning_curve(args.out, f"{args.algo} on {env_id}")
    env.close()
    eval_env.close()
    if curve is not None:
        print(f"learning curve: {curve}")
    print(f"{args.algo}: {run['steps_trained']} steps in {wall:.0f} s -> {args.out / 'model.zip'}")
    return run


def _shown(value: Any) -> str:
    return " ".join(map(str, value)) if isinstance(value, list) else str(value)


def _link_or_copy(source: Path, target: Path) -> None:
    """``target`` becomes a hard link to ``source`` (a copy where links are not possible)."""
    tmp = target.with_name(target.name + ".tmp")
    tmp.unlink(missing_ok=True)
    try:
        os.link(source, tmp)
    except OSError:
        shutil.copy2(source, tmp)
    os.replace(tmp, target)


if __name__ == "__main__":
    main()
