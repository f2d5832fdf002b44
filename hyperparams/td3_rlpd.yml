# TD3 with RLPD's ingredients (Ball et al., 2023, "Efficient Online RL with Offline Data"):
# symmetric sampling (sb3_demos.DemoReplayBuffer, half of every batch from 1000 IK
# demonstrations, noise std 0.1), LayerNorm in every Q-network, an ensemble of 10 critics whose TD
# target is the minimum over a random 2 of them (sb3_demos.RLPDTD3Policy), and an
# update-to-data ratio of 2 (gradient_steps). Departures from RLPD: TD3 instead of SAC (the
# actor loss stays TD3's -Q_1), UTD 2 instead of 20 and batch 256 (RLPD's) instead of
# hyperparams/td3.yml's 640, so a 10 000-step run fits these 2 CPU cores: one gradient step of
# the 10-critic ensemble at batch 256 takes ~45 ms on one core, about 15 min per 10 000 env steps.
# Settings otherwise as hyperparams/td3_ddpgfd.yml. Not yet tuned or measured against the other
# methods: a starting point.
# On ReacherPenaltyRandomSparse-v0 these are td3_ddpgfd.yml's settings from before its tuning
# (hyperparams/td3.yml's TD3 settings, demo_ratio 0.5): the study tuned DDPGfD alone.

ReacherPenaltySparse-v0: &td3-rlpd
  n_timesteps: 3000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 100
  train_freq: 1
  gradient_steps: 2
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256], n_critics=10, critic_layer_norm=True, n_target_critics=2)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltySparse-v0_ik_1000.npz
      env_id: ReacherPenaltySparse-v0
      <<: &ik-1000 {expert: ik, n_episodes: 1000, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback

ReacherPenaltyRandomSparse-v0:
  <<: *td3-rlpd
  n_timesteps: 10000
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
      env_id: ReacherPenaltyRandomSparse-v0
      <<: *ik-1000
