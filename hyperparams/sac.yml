# Vanilla SAC on the Reacher penalty-zone envs, the baseline of the demonstration methods.
# Same settings as hyperparams/td3.yml where SAC has the knob (batch 640, gamma 0.99, tau 0.01,
# one gradient step per env step, net_arch [256, 256]); SAC explores with its own entropy-tuned
# stochastic policy (ent_coef "auto"), so no action noise.
ReacherPenalty-v0: &sac-reacher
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
  ent_coef: "auto"
  policy_kwargs: "dict(net_arch=[256, 256])"

ReacherPenaltySparse-v0:
  <<: *sac-reacher

ReacherPenaltyRandomSparse-v0:
  <<: *sac-reacher
  n_timesteps: 20000

ReacherPenaltyRandom-v0:
  <<: *sac-reacher
  n_timesteps: 20000
