# Residual SAC on top of the IK expert (sb3_demos.ResidualActionWrapper): the
# executed action is clip(ik(obs) + 0.2 * a_res); the agent learns a_res (SB3's buffer stores it).
# The actor's output layer starts at zero (sb3_demos.ResidualSACPolicy), so the first
# policy is the expert exactly. The report's recipe: critic pre-heating for 600 steps with the
# exploration noise x5 (0.0667 * 5 in residual units = 2 degrees of correction), actor frozen.
# Settings otherwise as hyperparams/sac.yml; learning_starts 0 so that the base, not SB3's
# uniform warm-up, acts from the first step. 10 000 steps on the fixed-target ids.
# SAC has no action noise to amplify: its pre-heating keeps its own exploration (noise_scale 1)
# and freezes its entropy coefficient with the actor.

ReacherPenaltySparse-v0: &sac-residual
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
        base: ik
        residual_scale: 0.2
  callback:
    - sb3_demos.PreheatCallback:
        n_steps: 600
        noise_scale: 1.0

ReacherPenalty-v0:
  <<: *sac-residual

ReacherPenaltyRandomSparse-v0:
  <<: *sac-residual
  n_timesteps: 20000

ReacherPenaltyRandom-v0:
  <<: *sac-residual
  n_timesteps: 20000
