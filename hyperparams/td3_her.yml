# TD3 with hindsight experience replay, the vanilla baseline of hyperparams/td3_her_demos.yml.
# ReacherPenaltyGoal-v0 (random targets, sparse reward): the TD3 settings of hyperparams/td3.yml;
# HER relabels with future goals. FetchReach-v4 (--gym-packages gymnasium_robotics): rl_zoo3's own
# HER settings for FetchReach (its sac.yml / tqc.yml) with TD3's Gaussian action noise 0.1.
# FetchPush-v4: rl_zoo3's TQC settings for FetchPush (gamma 0.95, learning rate 1e-3, tau 0.05, HER
# future 4) made to fit 2 CPU cores: TD3, batch 256 instead of 2048 and net_arch [256, 256] instead
# of [512, 512, 512] (one gradient step ~10 ms instead of ~500 ms), 50 000 steps instead of 1e6,
# normalize, 1000 learning starts, noise 0.1; hyperparams/td3_her_demos.yml uses the same.
# FetchPickAndPlace-v4: the FetchPush-v4 settings (rl_zoo3's TQC settings for both tasks are the
# same) with 100 000 steps instead of 1e6.
ReacherPenaltyGoal-v0:
  n_timesteps: 20000
  policy: "MultiInputPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  gamma: 0.95
  tau: 0.01
  learning_starts: 200
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[256, 256])"

FetchReach-v4: &td3-her-fetch
  n_timesteps: !!float 20000
  policy: "MultiInputPolicy"
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  learning_starts: 1000
  normalize: true
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[64, 64])"
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"

FetchPush-v4:
  <<: *td3-her-fetch
  n_timesteps: !!float 50000
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"

FetchPickAndPlace-v4:
  <<: *td3-her-fetch
  n_timesteps: !!float 100000
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
