# Residual TD3 on Meta-World's own scripted policy (sb3_demos.ResidualActionWrapper with
# base: metaworld, the task's policy from metaworld.policies): the executed action is
# clip(scripted(obs) + 0.2 * a_res); the agent learns a_res, its actor's output layer starts at
# zero (sb3_demos.ResidualTD3Policy), so the first policy is the scripted one exactly. This is not
# learning from a few demonstrations: the scripted policy is queried at every step, as a
# controller is on a robot. hyperparams/td3_metaworld.yml's settings, except what the residual
# needs: learning_starts 0 (the base, not SB3's uniform warm-up, acts from the first step), the
# exploration noise std 0.5 in residual units (0.1 in action units, the vanilla's), and 1000 steps
# of critic pre-heating (sb3_demos.PreheatCallback: the actor frozen while the critics learn the
# base's values, the residual recipe of hyperparams/td3_residual.yml).

MetaWorld-assembly-v3: &td3-metaworld-residual
  n_timesteps: 40000
  policy: "sb3_demos.ResidualTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  env_wrapper:
    - sb3_demos.ResidualActionWrapper:
        base: metaworld
        residual_scale: 0.2
  callback:
    - sb3_demos.PreheatCallback:
        n_steps: 1000
        noise_scale: 1.0

MetaWorld-box-close-v3:
  <<: *td3-metaworld-residual

MetaWorld-coffee-push-v3:
  <<: *td3-metaworld-residual

MetaWorld-stick-pull-v3:
  <<: *td3-metaworld-residual

MetaWorld-reach-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-push-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-pick-place-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-door-open-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-drawer-open-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-hammer-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-peg-insert-side-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000

MetaWorld-disassemble-v3:
  <<: *td3-metaworld-residual
  n_timesteps: 50000
