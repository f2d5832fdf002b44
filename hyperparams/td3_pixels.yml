# Vanilla TD3 from pixels: the baseline of hyperparams/td3_pixels_ddpgfd.yml. The pixel ids
# (ReacherPenaltyPixels-v0, ReacherPenaltyRandomPixels-v0: 64x64x3 uint8 top-down images, sparse
# reward) with hyperparams/td3.yml's TD3 settings, except what CPU training forces, alike for
# every pixel YAML:
# - a small CNN (sb3_demos.SmallCNN: two strided conv layers of 16 and 32 channels, 64 features)
#   instead of SB3's NatureCNN; batch 128 instead of 640. A gradient step costs ~150 ms here with
#   SmallCNN at batch 128 against ~365 ms with NatureCNN (one torch thread, beside three other
#   runs on the two cores);
# - one encoder trained by the critics, read by the actor without gradient
#   (sb3_demos.CriticEncoderTD3Policy, as SAC-AE and DrQ do), with DrQ's random-shift augmentation
#   of up to 4 pixels in the gradient steps: with SB3's CnnPolicy (an encoder per network, the
#   actor's trained by the actor's loss alone) neither this entry nor the demo buffer's succeeded
#   once in 10 000 steps (one seed each, docs/benchmarks.md "Learning from pixels");
# - a buffer of 10 000 transitions (24 KB each: observation and next observation; SB3's
#   optimize_memory_usage would halve it but treats the 21-step time limit as a termination).
# Measured (docs/benchmarks.md "Learning from pixels", benchmarks/pixels.py): on the fixed target
# >= 0.9 held out by 10 000 steps on 1 of 3 seeds (at 10 000).
ReacherPenaltyPixels-v0: &td3-pixels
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

ReacherPenaltyRandomPixels-v0:
  <<: *td3-pixels
  n_timesteps: 20000
