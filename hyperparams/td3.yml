# Vanilla TD3 on the Reacher penalty-zone envs: the baseline every demonstration method is
# compared with. Settings follow the source report's DDPG runs (actor lr 1e-4, critic lr 1e-3,
# batch 640, gamma 0.99, tau 0.01, Gaussian noise 2 degrees, one gradient step per env step)
# where TD3 has the same knob; departures:
# - one learning rate for actor and critic (1e-3): a separate actor rate is a method of its own
#   (hyperparams/*_bc.yml);
# - net_arch [256, 256] instead of SB3's TD3 default [400, 300]: in the prototype runs it solved
#   the sparse task on more seeds, so the baseline gets the stronger choice;
# - Gaussian noise std 0.0667 in normalised action units = the report's 2 degrees of a 30 degree step.
# - dense ids: target policy smoothing noise 0.05 (clip 0.1) instead of TD3's 0.2 (clip 0.5).
#   0.2 in normalised units smooths the target over +-6 (up to 15) degrees of joint step, much
#   wider than the dense reward's peak (100 / sqrt(d^2 + 1) falls to a tenth 10 px off target).
#   With 0.2 the BC-initialised TD3 lost the task after pre-heating on 2 of 5 seeds (final eval
#   returns 5-1098); with 0.05 on none (990-1409; the expert: 1303). Vanilla TD3 solved 3/5 either
#   way, DDPGfD 5/5 either way (mean final return 1243 against 1452 with 0.2): so every TD3 YAML
#   uses 0.05 on the dense ids (benchmarks/td3_target_smoothing.py, docs/benchmarks.md).
ReacherPenaltySparse-v0: &td3-reacher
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

ReacherPenalty-v0:
  <<: *td3-reacher
  target_policy_noise: 0.05  # dense reward: see above
  target_noise_clip: 0.1

ReacherPenaltyRandom-v0:
  <<: *td3-reacher
  target_policy_noise: 0.05
  target_noise_clip: 0.1
  n_timesteps: 20000

ReacherPenaltyRandomSparse-v0:
  <<: *td3-reacher
  n_timesteps: 20000

# rl_zoo3 2.9.2's own entry, unchanged (its budget 3e5 env steps; `pip install ".[box2d]"`): the
# baseline of the LunarLanderContinuous-v3 entry of hyperparams/td3_ddpgfd.yml.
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
