# Gated residual TD3 on Meta-World's own scripted policy: td3_metaworld_residual.yml's settings
# with sb3_demos.GatedResidualTD3Policy. The executed action is clip(scripted(obs) + 0.2 * a), as
# there, but acting and the TD target take, per state, whichever the critics value more of the
# actor's correction and no correction (the scripted policy alone): IBRL's selection with the base
# as the IL proposal, so the base keeps acting where the critics do not yet value a correction
# above it; with act_margin=0.02 (IBRL's margin) acting (not the TD target) takes the correction
# only where the critics value it 0.02 above none. Like the residual it queries the scripted
# policy at every step (not a few-demonstration method). Nothing but the policy and its act_margin
# differs from td3_metaworld_residual.yml. The margin was measured on IBRL's four tasks
# (docs/benchmarks.md); the eight more tasks' entries carry it, unmeasured.

MetaWorld-assembly-v3: &td3-metaworld-gated-residual
  n_timesteps: 40000
  policy: "sb3_demos.GatedResidualTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 0
  train_freq: 2
  gradient_steps: 1
  policy_delay: 1
  target_policy_noise: 0.1
  target_noise_clip: 0.3
  n_steps: 3
  noise_type: "normal"
  noise_std: 0.5
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: metaworld
        residual_scale: 0.2
  callback:
    - sb3_demos.PreheatCallback:
        n_steps: 1000
        noise_scale: 1.0

MetaWorld-box-close-v3:
  <<: *td3-metaworld-gated-residual

MetaWorld-coffee-push-v3:
  <<: *td3-metaworld-gated-residual

MetaWorld-stick-pull-v3:
  <<: *td3-metaworld-gated-residual

MetaWorld-reach-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-push-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-pick-place-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-door-open-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-drawer-open-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-hammer-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-peg-insert-side-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000

MetaWorld-disassemble-v3:
  <<: *td3-metaworld-gated-residual
  n_timesteps: 50000
