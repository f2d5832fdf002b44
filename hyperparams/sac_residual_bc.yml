# Residual SAC on top of a behaviour-cloned policy file instead of the IK expert: the
# base is a normal SB3 model file. Make it first, e.g. a deliberately weak base from 50 demos:
#   sb3-demos collect --env ReacherPenaltyRandomSparse-v0 --episodes 50 --noise-std 0.1 \
#       --output demos/ReacherPenaltyRandomSparse-v0_ik_50.npz
#   sb3-demos bc --algo td3 --env ReacherPenaltyRandomSparse-v0 \
#       --demos demos/ReacherPenaltyRandomSparse-v0_ik_50.npz --output models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip
# (paths relative to the working directory). Everything else as hyperparams/sac_residual.yml.

ReacherPenaltySparse-v0: &sac-residual-bc
  n_timesteps: 10000
  policy: "sb3_demos.ResidualSACPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 0
  train_freq: 1
  gradient_steps: 1
  ent_coef: "auto"
  policy_kwargs: "dict(net_arch=[256, 256])"
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltySparse-v0_50.zip
        residual_scale: 0.2
  callback:
    - sb3_demos.PreheatCallback:
        n_steps: 600
        noise_scale: 1.0

ReacherPenalty-v0:
  <<: *sac-residual-bc
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenalty-v0_50.zip
        residual_scale: 0.2

ReacherPenaltyRandomSparse-v0:
  <<: *sac-residual-bc
  n_timesteps: 20000
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip
        residual_scale: 0.2

ReacherPenaltyRandom-v0:
  <<: *sac-residual-bc
  n_timesteps: 20000
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltyRandom-v0_50.zip
        residual_scale: 0.2
