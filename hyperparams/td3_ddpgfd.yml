# TD3 with a DDPGfD-style demonstration buffer (sb3_demos.DemoReplayBuffer): the
# demonstrations stay in the buffer for the whole run and every batch draws `demo_ratio` of its
# samples from them (the report's DDPGfD, without prioritised replay). The TD3 settings are
# those of hyperparams/td3.yml; departures from the report, besides those listed there:
# - demonstrations from the IK expert of this package (1000 episodes, action noise std 0.1 in
#   normalised units = 3 degrees), collected on the first run and cached under demos/;
# - learning_starts 100 as for vanilla TD3: the demo half of each batch carries the signal
#   from the first gradient step on.
ReacherPenaltySparse-v0: &td3-ddpgfd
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
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltySparse-v0_ik_1000.npz
      env_id: ReacherPenaltySparse-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback

ReacherPenalty-v0:
  <<: *td3-ddpgfd
  target_policy_noise: 0.05  # dense reward: see hyperparams/td3.yml
  target_noise_clip: 0.1
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenalty-v0_ik_1000.npz
      env_id: ReacherPenalty-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0

# ReacherPenaltyRandomSparse-v0: tuned with sb3-demos tune (benchmarks/tuning_studies.py,
# docs/benchmarks.md "Tuning the demonstration methods"), two workers on one SQLite study, 30 trials
# (21 complete, 9 pruned) of 10 000 steps, each worker (--seed 1 and 2) running:
#   sb3-demos tune --algo td3 --env ReacherPenaltyRandomSparse-v0 --conf-file hyperparams/td3_ddpgfd.yml
#       -n 10000 --n-evaluations 5 --eval-episodes 100 --sampler tpe --pruner median --n-startup-trials 10
#       --n-trials 30 --max-total-trials 30 --seed <worker> --storage sqlite:///studies.db
#       --study-name ReacherPenaltyRandomSparse-v0-ddpgfd
# Best trial (25) re-measured against the settings before it (the file's TD3 settings, demo_ratio
# 0.5) on fresh seeds 101-105 at 10 000 steps, 1000 held-out episodes: 0.976-0.997 (IQM 0.991)
# against 0.702-0.973 (IQM 0.942), paired difference +0.089 [95% CI +0.020, +0.193], and half the
# wall time (batch 256). Slower at first (0.24-0.45 at 2000 steps against 0.56-0.90), >= 0.92 from
# 4000 steps on. The values are the trial's, unrounded.
ReacherPenaltyRandomSparse-v0:
  <<: *td3-ddpgfd
  n_timesteps: 20000
  learning_rate: 0.0016271660233300378
  batch_size: 256
  gamma: 0.9983175272766397
  tau: 0.0021473919478191077
  noise_std: 0.16394698962376336
  replay_buffer_kwargs:
    demo_ratio: 0.164248355477535
    demos:
      path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
      env_id: ReacherPenaltyRandomSparse-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0

ReacherPenaltyRandom-v0:
  <<: *td3-ddpgfd
  target_policy_noise: 0.05  # dense reward: see hyperparams/td3.yml
  target_noise_clip: 0.1
  n_timesteps: 20000
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltyRandom-v0_ik_1000.npz
      env_id: ReacherPenaltyRandom-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0

# Gymnasium's LunarLander heuristic as the demonstrator (an expert nobody here wrote): rl_zoo3's
# own settings for vanilla TD3 (hyperparams/td3.yml's entry, unchanged, learning_starts 10000
# included) plus the demo buffer: 50 heuristic episodes with action noise std 0.1, a quarter of
# every batch. `pip install ".[box2d]"`.
LunarLanderContinuous-v3:
  n_timesteps: !!float 3e5
  policy: "MlpPolicy"
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 10000
  noise_type: "normal"
  noise_std: 0.1
  gradient_steps: 1
  train_freq: 1
  learning_rate: !!float 1e-3
  policy_kwargs: "dict(net_arch=[400, 300])"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    demos:
      path: demos/LunarLanderContinuous-v3_heuristic_50.npz
      env_id: LunarLanderContinuous-v3
      expert: "gymnasium.envs.box2d.lunar_lander:heuristic"
      n_episodes: 50
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback
