# SAC with a DDPGfD-style demonstration buffer (sb3_demos.DemoReplayBuffer): the
# demonstrations stay in the buffer for the whole run and every batch draws `demo_ratio` of its
# samples from them (the report's DDPGfD, without prioritised replay). The SAC settings are
# those of hyperparams/sac.yml. Demonstrations: the IK expert of this package, 1000 episodes
# with action noise std 0.1 in normalised units (3 degrees), collected on the first run and
# cached under demos/ (relative to the working directory).
ReacherPenaltySparse-v0: &sac-ddpgfd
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
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  callback:
    - sb3_demos.DemoBufferCallback
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltySparse-v0_ik_1000.npz
      env_id: ReacherPenaltySparse-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0

ReacherPenalty-v0:
  <<: *sac-ddpgfd
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenalty-v0_ik_1000.npz
      env_id: ReacherPenalty-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0

ReacherPenaltyRandomSparse-v0:
  <<: *sac-ddpgfd
  n_timesteps: 20000
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
      env_id: ReacherPenaltyRandomSparse-v0
      expert: ik
      n_episodes: 1000
      noise_std: 0.1
      seed: 0

ReacherPenaltyRandom-v0:
  <<: *sac-ddpgfd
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
