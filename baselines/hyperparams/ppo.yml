# PPO hyperparameters per env id (rl-zoo3 convention; see sac.yml for the keys).
# Starting values: SB3's defaults with shorter rollouts; not yet tuned (issue 13).
surf_env/Surf2D-v0: &ppo_board
  n_envs: 8
  normalize: true
  frame_stack: 4
  control_interval: 20
  n_steps: 256
  batch_size: 256
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  ent_coef: 0.0
  policy_kwargs: {log_std_init: -0.5, net_arch: [64, 64]}

surf_env/SheetWave2D-v0: *ppo_board

surf_env/SheetWave3D-v0: *ppo_board
surf_env/SheetWave3DSteep-v0: *ppo_board
