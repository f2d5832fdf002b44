# TD3 + the DDPGfD demo buffer (hyperparams/td3_ddpgfd.yml, unchanged) + Nair et al.'s (2018) BC
# term in the actor loss with the Q-filter: the term counts only on demonstrations the critic
# rates above the actor's own action (sb3_demos.BCRegularizerCallback, q_filter: true,
# TD3+BC's weight alpha 2.5; logs train/q_filter_kept). The same 1000 IK demonstrations feed both.
# Measured against the other methods on the random-target id (docs/benchmarks.md "Random targets:
# beyond DDPGfD") and on FetchPush-v4.
# On ReacherPenaltyRandomSparse-v0 these are td3_ddpgfd.yml's settings from before its tuning
# (hyperparams/td3.yml's TD3 settings, demo_ratio 0.5): the study tuned DDPGfD alone.

ReacherPenaltySparse-v0: &td3-qfilter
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
    demos: &sparse-demos
      path: demos/ReacherPenaltySparse-v0_ik_1000.npz
      env_id: ReacherPenaltySparse-v0
      <<: &ik-1000 {expert: ik, n_episodes: 1000, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCRegularizerCallback:
        demos: *sparse-demos
        alpha: 2.5
        q_filter: true

ReacherPenaltyRandomSparse-v0:
  <<: *td3-qfilter
  n_timesteps: 20000
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos: &random-sparse-demos
      path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
      env_id: ReacherPenaltyRandomSparse-v0
      <<: *ik-1000
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCRegularizerCallback:
        demos: *random-sparse-demos
        alpha: 2.5
        q_filter: true
