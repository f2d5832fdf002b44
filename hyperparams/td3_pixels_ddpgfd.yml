# TD3 + the DDPGfD demo buffer from pixels: hyperparams/td3_pixels.yml's settings, unchanged, plus
# 100 episodes of the IK expert acting from the simulator's state (a privileged expert: the file
# records the images; action noise std 0.1), kept all run, half of every batch (the sparse
# Reacher's demo ratio). 100 rather than td3_ddpgfd.yml's 1000 demonstrations: 12 KB per image
# (50 did as well as 1000 on the state task). Measured (docs/benchmarks.md "Learning from pixels"):
# on the fixed target >= 0.9 held out by 2000-3000 steps on 3 of 3 seeds.
ReacherPenaltyPixels-v0:
  n_timesteps: 10000
  policy: "sb3_demos.CriticEncoderTD3Policy"
  learning_rate: !!float 1e-3
  buffer_size: 10000
  batch_size: 128
  gamma: 0.99
  tau: 0.01
  learning_starts: 100
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256], features_extractor_class=get_class_by_name('sb3_demos.SmallCNN'), features_extractor_kwargs=dict(random_shift=4))"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltyPixels-v0_ik_100.npz
      env_id: ReacherPenaltyPixels-v0
      <<: &ik-100 {expert: ik, n_episodes: 100, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback

ReacherPenaltyRandomPixels-v0:
  n_timesteps: 20000
  policy: "sb3_demos.CriticEncoderTD3Policy"
  learning_rate: !!float 1e-3
  buffer_size: 10000
  batch_size: 128
  gamma: 0.99
  tau: 0.01
  learning_starts: 100
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256], features_extractor_class=get_class_by_name('sb3_demos.SmallCNN'), features_extractor_kwargs=dict(random_shift=4))"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos:
      path: demos/ReacherPenaltyRandomPixels-v0_ik_100.npz
      env_id: ReacherPenaltyRandomPixels-v0
      <<: *ik-100
  callback:
    - sb3_demos.DemoBufferCallback
