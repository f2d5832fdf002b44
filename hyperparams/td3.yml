# Vanilla TD3 on the Reacher penalty-zone envs: the baseline every demonstration method is
# compared with. Settings follow the source report's DDPG runs (SEED_NOTES.md section 3) where
# TD3 has the same knob; departures:
# - one learning rate for actor and critic (1e-3): a separate actor rate is a method of its own
#   (hyperparams/*_bc.yml);
# - net_arch [256, 256] instead of SB3's TD3 default [400, 300]: in the prototype runs it solved
#   the sparse task on more seeds, so the baseline gets the stronger choice;
# - Gaussian noise std 0.0667 in normalised action units = the report's 2 degrees of a 30 degree step.
ReacherPenalty-v0: &td3-reacher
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

ReacherPenaltySparse-v0:
  <<: *td3-reacher

ReacherPenaltyRandom-v0:
  <<: *td3-reacher
  n_timesteps: 20000

ReacherPenaltyRandomSparse-v0:
  <<: *td3-reacher
  n_timesteps: 20000
