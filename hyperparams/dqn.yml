# Vanilla DQN: the baseline of hyperparams/dqn_dqfd.yml. LunarLander-v3 is rl_zoo3 2.9.2's own
# entry, unchanged (its budget 1e5 env steps; `pip install ".[box2d]"`).

LunarLander-v3:
  n_timesteps: !!float 1e5
  policy: "MlpPolicy"
  learning_rate: !!float 6.3e-4
  batch_size: 128
  buffer_size: 50000
  learning_starts: 0
  gamma: 0.99
  target_update_interval: 250
  train_freq: 4
  gradient_steps: -1
  exploration_fraction: 0.12
  exploration_final_eps: 0.1
  policy_kwargs: "dict(net_arch=[256, 256])"
