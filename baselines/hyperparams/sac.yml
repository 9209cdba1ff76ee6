# SAC hyperparameters per env id, in the rl-zoo3 convention (one file per algorithm, one entry
# per env; `python -m baselines.train --algo sac --env surf_env/SheetWave2D-v0` reads the
# entry of its env, command-line flags override it). Keys: n_envs, normalize (VecNormalize of
# the observations), frame_stack (the last k observations: the flow is only partly observed),
# control_interval (SPH steps per action), and any keyword of the SB3 constructor.
# The sheet waves: SB3's defaults with a larger batch, not yet tuned (the README's sheet rows
# were trained with these).
surf_env/SheetWave2D-v0: &sac_sheet
  n_envs: 8
  normalize: true
  frame_stack: 4
  control_interval: 20
  learning_rate: 3.0e-4
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [256, 256]}

# the coarse 3D sheet waves: the same entries (3.3 ms per SPH step on one core)
surf_env/SheetWave3D-v0: *sac_sheet
surf_env/SheetWave3DSteep-v0: *sac_sheet

# Surf2D-v0: tuned by `python -m baselines.search --algo sac --env surf_env/Surf2D-v0` (its
# trial 1: the sheet's entry with gamma 0.98, tau 0.02, learning rate 3.5e-4;
# results/search/sac_surf2d/), with which three seeds held 0.027 / 0.029 / 0.133 against
# 0.054 / 0.538 / 0.770 untuned (README).
surf_env/Surf2D-v0:
  <<: *sac_sheet
  learning_rate: 3.5384535909065536e-4
  gamma: 0.98
  tau: 0.02
