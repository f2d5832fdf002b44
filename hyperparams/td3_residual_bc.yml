# Residual TD3 on top of a behaviour-cloned policy file instead of the IK expert: the
# base is a normal SB3 model file. Make it first, e.g. a deliberately weak base from 50 demos:
#   sb3-demos collect --env ReacherPenaltyRandomSparse-v0 --episodes 50 --noise-std 0.1 \
#       --output demos/ReacherPenaltyRandomSparse-v0_ik_50.npz
#   sb3-demos bc --algo td3 --env ReacherPenaltyRandomSparse-v0 \
#       --demos demos/ReacherPenaltyRandomSparse-v0_ik_50.npz --output models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip
# (paths relative to the working directory). Everything else as hyperparams/td3_residual.yml.
# Departures on ReacherPenaltyRandomSparse-v0 (benchmarks/residual_learning.py, docs/benchmarks.md):
# - exploration noise std 0.333 in residual units, i.e. the report's 2 degrees of executed joint
#   step at residual scale 0.2 (0.0667 gives 0.4 degrees): on a weak base (BC from 50 demos,
#   78.5%) +15.2 points in 20 000 steps against +11.2 (5 seeds each, gamma 0.99);
# - gamma 0.9 instead of the report's 0.99: SB3 bootstraps through the 21-step time limit, so
#   with 0.99 the critic values staying on target over ~100 steps (up to 20 / (1 - 0.99) = 2000);
#   0.9 keeps it to the next ~10 steps, about an episode. Of 16 one-seed variants of the 0.99
#   setting (95.0%), gamma 0.9 was the best (98.0%; 0.95 and 0.8: 97.0%); on 5 seeds it gives
#   94.0-98.0% (+17.4 points) against 90.5-95.5% (+15.2) with 0.99, better on every seed.
ReacherPenaltySparse-v0:
  n_timesteps: 10000
  policy: "sb3_demos.policies.ResidualTD3Policy"
  env_wrapper:
    - sb3_demos.wrappers.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltySparse-v0_50.zip
        residual_scale: 0.2
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 0
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - sb3_demos.preheat.PreheatCallback:
        n_steps: 600
        noise_scale: 5.0

ReacherPenalty-v0:
  target_policy_noise: 0.05  # dense reward: see hyperparams/td3.yml
  target_noise_clip: 0.1
  n_timesteps: 10000
  policy: "sb3_demos.policies.ResidualTD3Policy"
  env_wrapper:
    - sb3_demos.wrappers.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenalty-v0_50.zip
        residual_scale: 0.2
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 0
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - sb3_demos.preheat.PreheatCallback:
        n_steps: 600
        noise_scale: 5.0

ReacherPenaltyRandomSparse-v0:
  n_timesteps: 20000
  policy: "sb3_demos.policies.ResidualTD3Policy"
  env_wrapper:
    - sb3_demos.wrappers.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip
        residual_scale: 0.2
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.9  # see the header
  tau: 0.01
  learning_starts: 0
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.333  # 2 degrees of executed joint step at residual scale 0.2 (see the header)
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - sb3_demos.preheat.PreheatCallback:
        n_steps: 600
        noise_scale: 5.0

ReacherPenaltyRandom-v0:
  target_policy_noise: 0.05  # dense reward: see hyperparams/td3.yml
  target_noise_clip: 0.1
  n_timesteps: 20000
  policy: "sb3_demos.policies.ResidualTD3Policy"
  env_wrapper:
    - sb3_demos.wrappers.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltyRandom-v0_50.zip
        residual_scale: 0.2
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 0
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"
  callback:
    - sb3_demos.preheat.PreheatCallback:
        n_steps: 600
        noise_scale: 5.0
