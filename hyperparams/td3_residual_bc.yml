# Residual TD3 on top of a behaviour-cloned policy file instead of the IK expert: the
# base is a normal SB3 model file. Make it first, e.g. a deliberately weak base from 50 demos:
#   sb3-demos collect --env ReacherPenaltyRandomSparse-v0 --episodes 50 --noise-std 0.1 \
#       --output demos/ReacherPenaltyRandomSparse-v0_ik_50.npz
#   sb3-demos bc --algo td3 --env ReacherPenaltyRandomSparse-v0 \
#       --demos demos/ReacherPenaltyRandomSparse-v0_ik_50.npz --output models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip
# (paths relative to the working directory). Everything else as hyperparams/td3_residual.yml.
# Departures on ReacherPenaltyRandomSparse-v0 (benchmarks/residual_learning.py, docs/benchmarks.md),
# measured on a weak base (BC from 50 demos: 82.2% success on 1000 held-out episodes), 20 000
# steps, 5 seeds, success of the final models on those 1000 episodes:
# - exploration noise of 2 degrees of executed joint step (the report's), i.e. std 2 / 30 / scale
#   in residual units (0.333 at residual scale 0.2): 91.5-94.6% against 82.6-91.5% with the
#   other residual YAMLs' 0.0667 = 0.4 degrees (scale 0.2, gamma 0.99);
# - gamma 0.9 instead of the report's 0.99: 94.8-98.0% (scale 0.2). SB3 bootstraps through the
#   21-step time limit, so with 0.99 the critic values staying on target over ~100 steps (up to
#   20 / (1 - 0.99) = 2000); 0.9 keeps it to the next ~10 steps, about an episode;
# - residual scale 0.3 instead of 0.2 (noise std 0.222, still 2 degrees): 97.8-98.8%. At 0.2 the
#   residual stalls 30-50 px from targets near the edge of the arm's reach, where it saturates
#   or exactly cancels the base's action.
# Pre-heating multiplies the noise by 5 as everywhere (PreheatCallback noise_scale 5): on
# ReacherPenaltyRandomSparse-v0 that is std 0.222 x 5 = 1.11 in residual units, not the 2 degrees
# of the other ids: 37% of the pre-heating residual actions fall outside [-1, 1] and are
# clipped (to a 9-degree correction), so pre-heating there samples mostly large corrections.

ReacherPenaltySparse-v0: &td3-residual-bc
  n_timesteps: 10000
  policy: "sb3_demos.ResidualTD3Policy"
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
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltySparse-v0_50.zip
        residual_scale: 0.2
  callback:
    - sb3_demos.PreheatCallback:
        n_steps: 600
        noise_scale: 5.0

ReacherPenalty-v0:
  <<: *td3-residual-bc
  target_policy_noise: 0.05
  target_noise_clip: 0.1
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenalty-v0_50.zip
        residual_scale: 0.2

# ReacherPenaltyRandomSparse-v0, then tuned with sb3-demos tune (benchmarks/tuning_studies.py,
# docs/benchmarks.md "Tuning the demonstration methods"): two workers on one SQLite study, 30 trials
# (22 complete, 8 pruned) of 10 000 steps on the 50-demo base, gamma held at 0.9, each worker
# (--seed 1 and 2) running:
#   sb3-demos tune --algo td3 --env ReacherPenaltyRandomSparse-v0 --conf-file hyperparams/td3_residual_bc.yml
#       -n 10000 --n-evaluations 5 --eval-episodes 100 --sampler tpe --pruner median --n-startup-trials 10
#       --n-trials 30 --max-total-trials 30 --seed <worker> --storage sqlite:///studies.db
#       --study-name ReacherPenaltyRandomSparse-v0-residual --fix one_minus_gamma=0.1
# Best trial (22) re-measured against the settings above (scale 0.3, batch 640, lr 1e-3, tau 0.01,
# one gradient step per step, 600 pre-heating steps at noise x5) on fresh seeds 101-105 at 10 000
# steps, 1000 held-out episodes: 0.903-0.974 (IQM 0.961) against 0.873-0.940 (IQM 0.914), paired
# difference +0.041 [95% CI +0.014, +0.075], a third of the wall time (batch 64, 9 gradient steps
# every 9 env steps). It uses a much larger residual (scale 0.81: up to 24 degrees of correction
# per step), so the noise std 0.222 is ~5 degrees of executed joint step. Values the trial's, unrounded.
ReacherPenaltyRandomSparse-v0:
  <<: *td3-residual-bc
  n_timesteps: 20000
  learning_rate: 0.001285034816074692
  batch_size: 64
  gamma: 0.9
  tau: 0.03441006671256914
  train_freq: 9
  gradient_steps: 9
  noise_std: 0.222
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip
        residual_scale: 0.8098882408115389
  callback:
    - sb3_demos.PreheatCallback:
        n_steps: 340
        noise_scale: 2.1667637668202384

ReacherPenaltyRandom-v0:
  <<: *td3-residual-bc
  target_policy_noise: 0.05
  target_noise_clip: 0.1
  n_timesteps: 20000
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: models/bc_td3_ReacherPenaltyRandom-v0_50.zip
        residual_scale: 0.2
