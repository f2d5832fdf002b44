# TD3 with hindsight experience replay, the vanilla baseline of hyperparams/td3_her_demos.yml.
# ReacherPenaltyGoal-v0 (random targets, sparse reward): the TD3 settings of hyperparams/td3.yml;
# HER relabels with future goals. FetchReach-v4 (--gym-packages gymnasium_robotics): rl_zoo3's own
# HER settings for FetchReach (its sac.yml / tqc.yml) with TD3's Gaussian action noise 0.1.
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

FetchReach-v4:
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
