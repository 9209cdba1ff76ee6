"""Training a surf_env board with RLlib (PPO, RLlib's new API stack), on a local Ray runtime or
a cluster: the env is registered by name, and each EnvRunner actor builds its boards itself.

    pip install '.[rllib]'
    python -m baselines.rllib_example --iterations 5                      # a local runtime
    python -m baselines.rllib_example --address auto --env-runners 8      # the cluster of this node

``register_env`` stores the creator below in Ray's registry; an EnvRunner (a remote worker
process) calls it, which imports surf_env there and builds ``SurfEnv`` with the run's
settings. Every node needs the package installed (the Rust extension is compiled per
platform). The relaxed flow is cached per worker in the env's cache folder (the first reset on
a node relaxes the scene once). One iteration samples ``--batch`` env steps and runs PPO's
epochs on them; the script prints a line per iteration (episode return, env steps, seconds)
and saves a checkpoint to ``--out``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

#: The name the env is registered under in Ray.
ENV_NAME = "surf_env_rllib"


def make_env(env_config: dict[str, Any]):
    """The creator Ray calls inside each EnvRunner: imports surf_env there (not on the driver
    only), so the worker builds its own boards. ``env_config`` holds SurfEnv's keywords."""
    import surf_env

    settings = {k: v for k, v in dict(env_config).items() if k != "env_id" and v is not None}
    return surf_env.SurfEnv(scene=surf_env.ENV_SCENES[env_config["env_id"]], **settings)


def build_config(args: argparse.Namespace):
    from ray.rllib.algorithms.ppo import PPOConfig

    env_config: dict[str, Any] = {
        "env_id": args.env,
        "control_interval": args.control_interval,
        "episode_time": args.episode_time,
        "num_threads": 1,
    }
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=env_config)
        .env_runners(
            num_env_runners=args.env_runners,
            num_envs_per_env_runner=1,
            num_cpus_per_env_runner=1,
            rollout_fragment_length="auto",
        )
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=args.batch,
            minibatch_size=min(args.batch, 128),
            num_epochs=args.epochs,
            lr=3e-4,
            gamma=0.99,
        )
        .debugging(seed=args.seed)
    )


def train(args: argparse.Namespace) -> list[dict[str, float]]:
    """Runs ``args.iterations`` PPO iterations; returns one summary per iteration."""
    import ray
    from ray.tune.registry import register_env

    started_here = not ray.is_initialized()
    if started_here:
        if args.address == "local":
            ray.init(num_cpus=args.cpus, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=args.address, log_to_driver=False)
    register_env(ENV_NAME, make_env)
    algo = build_config(args).build_algo()
    rows = []
    try:
        for i in range(args.iterations):
            t0 = time.perf_counter()
            result = algo.train()
            runners = result.get("env_runners", {})
            rows.append(
                {
                    "iteration": i + 1,
                    "episode_return_mean": float(runners.get("episode_return_mean", float("nan"))),
                    "env_steps": float(
                        result.get(
                            "num_env_steps_sampled_lifetime",
                            runners.get("num_env_steps_sampled_lifetime", float("nan")),
                        )
                    ),
                    "seconds": time.perf_counter() - t0,
                }
            )
            r = rows[-1]
            print(
                f"iteration {r['iteration']}: episode return {r['episode_return_mean']:.3f}, "
                f"env steps {r['env_steps']:.0f}, {r['seconds']:.1f} s",
                flush=True,
            )
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            algo.save_to_path(str(args.out.resolve()))
            print(f"checkpoint: {args.out}")
    finally:
        algo.stop()
        if started_here:
            ray.shutdown()
    return rows


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="surf_env/SheetWave2D-v0", help="a registered env id (its scene)")
    ap.add_argument("--address", default="local", help="'local' (a runtime of --cpus), 'auto' or an address")
    ap.add_argument("--cpus", type=int, default=2, help="CPUs of a local runtime")
    ap.add_argument("--env-runners", type=int, default=1, help="remote EnvRunner actors")
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--batch", type=int, default=1000, help="env steps per iteration")
    ap.add_argument("--epochs", type=int, default=4)
    ap.add_argument("--control-interval", type=int, default=20)
    ap.add_argument(
        "--episode-time", type=float, default=None, help="seconds of control (default: the scene's)"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="checkpoint folder")
    return ap


def main() -> None:
    ap = parser()
    args = ap.parse_args()
    for name in ("cpus", "env_runners", "iterations", "batch", "epochs", "control_interval"):
        if getattr(args, name) < (0 if name == "env_runners" else 1):
            ap.error(f"--{name.replace('_', '-')} must be >= {0 if name == 'env_runners' else 1}")
    train(args)


if __name__ == "__main__":
    main()
