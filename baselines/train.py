"""Trains PPO, SAC or TQC (stable-baselines3, sb3-contrib) on a board scene through the native
vector env.

    python -m baselines.train --algo sac --env surf_env/SheetWave2D-v0 --minutes 120 --out out/sac

Hyperparameters come from ``baselines/hyperparams/<algo>.yml`` (rl-zoo3 convention, the entry
of the env id; ``--hyperparams FILE`` for another file); the flags below override them. The
observations pass VecNormalize (``normalize``) and VecFrameStack (``frame_stack``) as the entry
says, and ``baselines.evaluate`` replays the same pipeline.

Writes to --out: ``model.zip`` (final), ``vecnormalize.pkl`` (the normalisation statistics),
``checkpoints/``, ``best/best_model.zip`` and ``evaluations.npz`` (EvalCallback),
``progress.csv`` (SB3's CSV log) and TensorBoard event files (``tensorboard --logdir OUT``),
``learning_curve.png``, and ``run.json`` (algorithm, hyperparameters, pipeline, seed, control
interval, scene, steps trained, wall time, versions: ``baselines.evaluate`` reads it). Training
stops at --steps or after --minutes of wall time, whichever comes first.

--vec-env native (the default) is the native batch (``surf_env.make_sb3_vec_env``: all envs
stepped in one Rust call; a finished env is reset alone, the others are not stepped); --vec-env
dummy is SB3's DummyVecEnv over ``SurfEnv`` copies (the same trajectories, one env at a time).
Run two trainings at once to use both cores.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from .profiles import add_profile_argument, profile_in_force
from .start_kick import add_kick_args, start_kick

DEFAULT_SCENE = "surf_board_2d"
#: The progress bar's resolution (per mille of the budget).
BAR_UNITS = 1000


def budget_fraction(steps: int, max_steps: int, elapsed: float, seconds: float) -> float:
    """How much of the training budget is used: training stops at --steps or after --minutes,
    whichever comes first, so the larger of the two fractions (at most 1)."""
    return min(max(steps / max_steps, elapsed / seconds), 1.0)


def _callbacks(
    args: argparse.Namespace, out: Path, eval_env: Any, num_envs: int, norm: Any | None
) -> list[Any]:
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
        """A tqdm progress bar over the budget that ends training first, --steps or --minutes
        (``budget_fraction``), so that it reaches 100 % when training stops (SB3's own bar
        needs `rich` and counts steps only)."""

        def __init__(self, max_steps: int, seconds: float):
            super().__init__()
            self.max_steps, self.seconds = max_steps, seconds
            self.start = time.perf_counter()
            self.steps = 0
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
            self.steps += self.training_env.num_envs
            f = budget_fraction(self.steps, self.max_steps, time.perf_counter() - self.start, self.seconds)
            self.bar.update(round(f * BAR_UNITS) - self.bar.n)
            self.bar.set_postfix_str(f"{self.steps} steps", refresh=False)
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

    # SB3 counts callback frequencies in calls, one per step of the whole batch.
    every = max(args.eval_every // num_envs, 1)
    return [
        WallClockBudget(args.minutes * 60.0),
        TqdmBar(args.steps, args.minutes * 60.0),
        CheckpointCallback(max(args.checkpoint_every // num_envs, 1), str(out / "checkpoints"), "model"),
        EvalCallback(
            eval_env,
            n_eval_episodes=args.eval_episodes,
            eval_freq=every,
            log_path=str(out),
            best_model_save_path=str(out / "best"),
            callback_on_new_best=None if norm is None else SaveNormalizerOnBest(),
            deterministic=True,
            verbose=0,
        ),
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
        help="continue training a saved model (.zip of the same --algo; SAC's replay buffer is not kept)",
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
    from stable_baselines3.common.logger import configure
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
        discount=gamma if args.charge_discount is None else args.charge_discount,
        start_velocity=args.start_velocity,
        start_pitch_rate=args.start_pitch_rate,
        start_offset=args.start_offset,
        start_pitch=args.start_pitch,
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
    if args.init_from is not None:
        if not args.init_from.exists():
            ap.error(f"--init-from {args.init_from}: no such model file")
        model = cls.load(str(args.init_from), env=env, device="cpu")
        hyper = {"init_from": str(args.init_from)}
        if args.algo in ("sac", "tqc"):  # refill the (empty) replay buffer before the updates resume
            model.learning_starts = int(model.num_timesteps) + 2_000
    else:
        model = cls("MlpPolicy", env, seed=args.seed, device="cpu", verbose=0, **hyper)
    formats = ["csv"]
    try:
        import tensorboard  # noqa: F401

        formats.append("tensorboard")
    except ImportError:
        pass
    model.set_logger(configure(str(args.out), formats))
    started = time.perf_counter()
    start_steps = int(model.num_timesteps)
    model.learn(
        args.steps,
        callback=_callbacks(args, args.out, eval_env, num_envs, norm),
        reset_num_timesteps=args.init_from is None,
    )
    wall = time.perf_counter() - started
    model.save(str(args.out / "model.zip"))
    if norm is not None:
        norm.save(str(args.out / VECNORMALIZE_FILE))
    run = {
        "algo": args.algo,
        "label": args.algo,
        "seed": args.seed,
        "eval_seed": args.seed + 10_000,
        "scene": scene,
        "env_id": env_id,
        "profile": profile_in_force(scene, args.profile),
        "controller": args.controller,
        "t_range": list(eval_env.get_attr("settings")[0].t_range),  # what the env resolved
        "law": law,
        "target_range": list(args.target_range),
        "control_interval": control_interval,
        "episode_time": args.episode_time,
        "num_envs": num_envs,
        "charge_discount": gamma if args.charge_discount is None else args.charge_discount,
        "normalize": normalize,
        "frame_stack": frame_stack,
        "start_kick": start_kick(
            args.start_velocity, args.start_pitch_rate, args.start_offset, args.start_pitch
        ),
        "vec_env": args.vec_env,
        "steps_trained": int(model.num_timesteps),  # in all, with those of --init-from
        "steps_this_run": int(model.num_timesteps) - start_steps,
        "step_budget": args.steps,
        "minutes_budget": args.minutes,
        "wall_seconds": round(wall, 1),
        "hyperparameters": hyper,
        "versions": {
            "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__,
            "surf_env": surf_env.__version__,
            "numpy": np.__version__,
        },
    }
    parent = None if args.init_from is None else args.init_from.parent / "run.json"
    if parent is not None and parent.exists():  # the wall time of the whole training, all runs
        before = json.loads(parent.read_text())
        run["wall_seconds_total"] = round(before.get("wall_seconds_total", before["wall_seconds"]) + wall, 1)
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


if __name__ == "__main__":
    main()
