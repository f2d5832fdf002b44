# SAC with hindsight experience replay, the vanilla baseline of hyperparams/sac_her_demos.yml.
# FetchReach-v4 (--gym-packages gymnasium_robotics): rl_zoo3's own sac.yml entry for FetchReach
# (gamma 0.95, learning rate 1e-3, batch 256, 1000 learning starts, normalize, net_arch [64, 64],
# HER future 4, 20 000 steps). FetchPush-v4 / FetchPickAndPlace-v4: rl_zoo3's TQC settings for these
# tasks (gamma 0.95, learning rate 1e-3, tau 0.05, HER future 4) made to fit 2 CPU cores, the
# departures of hyperparams/td3_her.yml: batch 256 instead of 2048, net_arch [256, 256] instead of
# [512, 512, 512], normalize and 1000 learning starts as for FetchReach, 50 000 / 100 000 steps
# instead of 1e6. Cost: one env step with one gradient step took ~29 ms with three jobs sharing the
# two cores (16 ms alone in an earlier measurement), 13-24 min per 50 000 steps.
# ReacherPenaltyGoal-v0: the settings of hyperparams/td3_her.yml's entry without the action noise
# (SAC explores by its entropy). hyperparams/sac_her_demos.yml uses the same. Not yet measured on
# the Fetch tasks (the TD3 entries are: docs/benchmarks.md).
ReacherPenaltyGoal-v0:
  n_timesteps: 20000
  policy: "MultiInputPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  gamma: 0.95
  tau: 0.01
  learning_starts: 200
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[256, 256])"

FetchReach-v4: &sac-her-fetch
  n_timesteps: !!float 20000
  policy: "MultiInputPolicy"
  buffer_size: 1000000
  ent_coef: "auto"
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  learning_starts: 1000
  normalize: true
  policy_kwargs: "dict(net_arch=[64, 64])"
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"

FetchPush-v4:
  <<: *sac-her-fetch
  n_timesteps: !!float 50000
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"

FetchPickAndPlace-v4:
  <<: *sac-her-fetch
  n_timesteps: !!float 100000
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
