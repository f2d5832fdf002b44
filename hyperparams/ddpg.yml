# Vanilla DDPG on the Reacher penalty-zone envs (the report's algorithm), the baseline of the
# demonstration methods. The report's settings: batch 640, gamma 0.99,
# tau 0.01, Gaussian noise 2 degrees (0.0667 of a 30 degree step), one gradient step per env
# step, 3000 steps. Departures: one learning rate (1e-3) for actor and critic (a separate actor
# rate is a method of its own, hyperparams/*_bc.yml); net_arch [256, 256] as for TD3.
ReacherPenalty-v0: &ddpg-reacher
  n_timesteps: 3000
  policy: "MlpPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 100
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"

ReacherPenaltySparse-v0:
  <<: *ddpg-reacher

ReacherPenaltyRandomSparse-v0:
  <<: *ddpg-reacher
  n_timesteps: 20000

ReacherPenaltyRandom-v0:
  <<: *ddpg-reacher
  n_timesteps: 20000
