"""A sha256 of deterministic rollouts through the Python envs, to show two builds give bitwise the
same trajectories through the RL wing: run it with each build's interpreter (e.g. a venv with
the old commit's wheel) from outside the source tree, and compare the digests.

    python3 scripts/rollout_digest.py CACHE_DIR [OVERRIDE ...]

OVERRIDEs are scene overrides (TOML syntax) passed to every env, e.g. 'numerics.profile="robust"'
to digest a profile other than the scene's own.
"""

from __future__ import annotations

import hashlib
import sys

import numpy as np

import surf_env


def main() -> None:
    cache = sys.argv[1] if len(sys.argv) > 1 else "out/digest_cache"
    overrides = tuple(sys.argv[2:])
    h = hashlib.sha256()

    def feed(*xs) -> None:
        for x in xs:
            h.update(np.asarray(x, dtype=np.float64).tobytes())

    rng = np.random.default_rng(7)
    for controller in ("external", "ode_residual", "ode", "none"):
        env = surf_env.SurfEnv(
            cache_dir=cache, overrides=overrides, controller=controller, control_interval=7, episode_time=0.6
        )
        for seed in (0, 1):
            obs, info = env.reset(seed=seed)
            feed(obs, info["Z"], info["t"])
            while True:
                a = rng.uniform(-1, 1, size=(1,)).astype(np.float32)
                obs, r, term, trunc, info = env.step(a)
                board = [info["board"][k] for k in surf_env.BOARD_KEYS]
                feed(obs, r, info["Z"], info["T"], info["t"], info["early_end_penalty"], board)
                if term or trunc:
                    h.update(info.get("reason", "").encode())
                    break
    vec = surf_env.SurfVectorEnv(
        3, cache_dir=cache, overrides=overrides, control_interval=9, episode_time=0.3
    )
    feed(vec.reset(seed=11)[0])
    for _ in range(40):
        obs, r, term, trunc, info = vec.step(rng.uniform(-1, 1, size=(3, 1)).astype(np.float32))
        feed(obs, r, term, trunc, info["Z"], info["T"], info["t"])
    print(h.hexdigest())


if __name__ == "__main__":
    main()
