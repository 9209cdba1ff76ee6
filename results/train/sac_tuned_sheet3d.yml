# trial 1 of /work/search/sac_surf2d (Surf2D-v0), applied to the 15-degree 3D sheet
surf_env/SheetWave3DSteep-v0:
  batch_size: 256
  control_interval: 20
  frame_stack: 4
  gamma: 0.98
  gradient_steps: 1
  learning_rate: 0.00035384535909065536
  learning_starts: 2000
  n_envs: 8
  normalize: true
  policy_kwargs:
    net_arch:
    - 256
    - 256
  tau: 0.02
  train_freq: 1
