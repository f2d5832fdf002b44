# TD3 with hindsight experience replay on the goal-conditioned Reacher (random targets, sparse
# reward). The same TD3 settings as hyperparams/td3.yml; HER relabels with future goals.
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
