# TQC (sb3-contrib) hyperparameters per env id, in the rl-zoo3 convention (one file per algorithm, one entry
# per env; `python -m baselines.train --algo tqc --env surf_env/SheetWave2D-v0` reads the
# entry of its env, command-line flags override it). Keys: n_envs, normalize (VecNormalize of
# the observations), frame_stack (the last k observations: the flow is only partly observed),
# control_interval (SPH steps per action), and any keyword of the SB3 constructor.
# Starting values: SB3's defaults with a larger batch; not yet tuned (issue 13).
surf_env/Surf2D-v0: &tqc_board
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

surf_env/SheetWave2D-v0: *tqc_board

surf_env/SheetWave3D-v0: *tqc_board
surf_env/SheetWave3DSteep-v0: *tqc_board
