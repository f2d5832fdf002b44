# TD3 with DDPGfD's prioritised replay (Vecerik et al., 2017; sb3_demos.buffers.priorities): demonstrations
# and the agent's transitions form one pool sampled in proportion to priority ** alpha, with
# priority |TD error| + 1e-3, plus 0.1 for demonstrations (demo_ratio: null: the demonstrations'
# share of a batch follows their priorities and is logged as train/demo_ratio). alpha 0.6 (PER's);
# no importance-sampling weights (SB3's losses take none; see sb3_demos.buffers.priorities). Settings
# otherwise as hyperparams/td3_ddpgfd.yml (same 1000 IK demonstrations, noise std 0.1).
# DemoBufferCallback hands the buffer the model whose TD errors set the priorities. Not yet
# measured against the other methods.
# On ReacherPenaltyRandomSparse-v0 these are td3_ddpgfd.yml's settings from before its tuning
# (hyperparams/td3.yml's TD3 settings, demo_ratio 0.5): the study tuned DDPGfD alone.

ReacherPenaltySparse-v0: &td3-per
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
    demo_ratio: null
    prioritized: true
    priority_alpha: 0.6
    priority_eps: !!float 1e-3
    priority_eps_demo: 0.1
    demos:
      path: demos/ReacherPenaltySparse-v0_ik_1000.npz
      env_id: ReacherPenaltySparse-v0
      <<: &ik-1000 {expert: ik, n_episodes: 1000, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback

ReacherPenaltyRandomSparse-v0:
  <<: *td3-per
  n_timesteps: 20000
  replay_buffer_kwargs:
    demo_ratio: null
    prioritized: true
    priority_alpha: 0.6
    priority_eps: !!float 1e-3
    priority_eps_demo: 0.1
    demos:
      path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
      env_id: ReacherPenaltyRandomSparse-v0
      <<: *ik-1000
