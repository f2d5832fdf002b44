# TD3 starting from the clone on Meta-World: hyperparams/td3_metaworld_ddpgfd.yml (td3_metaworld.yml's
# settings plus the same demo buffer) with the recipe that worked on LunarLanderContinuous
# (hyperparams/td3_bc.yml's entry there), untuned on Meta-World:
# - the actor cloned from the same demonstrations at the start (every demonstration, no validation
#   split, 1000 epochs: td3_metaworld_demos.yml's (IBRL's) cloning), learning_starts 0 (SB3's uniform
#   warm-up would replace the clone's actions);
# - 2000 env steps of critic pre-heating (the clone acts with the exploration noise, its weights
#   frozen), then the actor's learning rate 1e-4 warmed up from 0 over 2000 steps, and the
#   Q-filtered BC term (TD3+BC's alpha 2.5) in the actor loss.
# 3 demonstrations on IBRL's four tasks, 10 on the eight others.
# Pilot (benchmarks/metaworld_demos.py, assembly, seed 1): 0.00 held out at every checkpoint. The
# clone (0.84 / 0.48 / 0.74 on 50 new placements for cloning seeds 0 / 1 / 2) falls from 0.55 to
# 0.05 on 20 placements with the exploration noise (std 0.1, cloning seed 1), so the pre-heating
# sees no success, Q stays near 0 and the BC term's weight, mean|Q| / alpha, vanishes with it:
# the released actor follows the critic's noise (500 steps after the release its actions are a
# mean 0.38 from the demonstrated ones, which the clone fit to an MSE of 0.006). Not the demo
# YAML; kept as the measured case.

MetaWorld-assembly-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-assembly-v3
      path: demos/MetaWorld-assembly-v3_metaworld_3.npz
      env_id: MetaWorld-assembly-v3
      <<: &scripted3 {expert: metaworld, n_episodes: 3, noise_std: 0.0, seed: 0, only_successful: true}
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-assembly-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-assembly-v3
        alpha: 2.5
        q_filter: true

MetaWorld-box-close-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-box-close-v3
      path: demos/MetaWorld-box-close-v3_metaworld_3.npz
      env_id: MetaWorld-box-close-v3
      <<: *scripted3
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-box-close-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-box-close-v3
        alpha: 2.5
        q_filter: true

MetaWorld-coffee-push-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-coffee-push-v3
      path: demos/MetaWorld-coffee-push-v3_metaworld_3.npz
      env_id: MetaWorld-coffee-push-v3
      <<: *scripted3
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-coffee-push-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-coffee-push-v3
        alpha: 2.5
        q_filter: true

MetaWorld-stick-pull-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-stick-pull-v3
      path: demos/MetaWorld-stick-pull-v3_metaworld_3.npz
      env_id: MetaWorld-stick-pull-v3
      <<: *scripted3
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-stick-pull-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-stick-pull-v3
        alpha: 2.5
        q_filter: true

MetaWorld-reach-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-reach-v3
      path: demos/MetaWorld-reach-v3_metaworld_10.npz
      env_id: MetaWorld-reach-v3
      <<: &scripted10 {expert: metaworld, n_episodes: 10, noise_std: 0.0, seed: 0, only_successful: true}
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-reach-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-reach-v3
        alpha: 2.5
        q_filter: true

MetaWorld-push-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-push-v3
      path: demos/MetaWorld-push-v3_metaworld_10.npz
      env_id: MetaWorld-push-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-push-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-push-v3
        alpha: 2.5
        q_filter: true

MetaWorld-pick-place-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-pick-place-v3
      path: demos/MetaWorld-pick-place-v3_metaworld_10.npz
      env_id: MetaWorld-pick-place-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-pick-place-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-pick-place-v3
        alpha: 2.5
        q_filter: true

MetaWorld-door-open-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-door-open-v3
      path: demos/MetaWorld-door-open-v3_metaworld_10.npz
      env_id: MetaWorld-door-open-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-door-open-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-door-open-v3
        alpha: 2.5
        q_filter: true

MetaWorld-drawer-open-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-drawer-open-v3
      path: demos/MetaWorld-drawer-open-v3_metaworld_10.npz
      env_id: MetaWorld-drawer-open-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-drawer-open-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-drawer-open-v3
        alpha: 2.5
        q_filter: true

MetaWorld-hammer-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-hammer-v3
      path: demos/MetaWorld-hammer-v3_metaworld_10.npz
      env_id: MetaWorld-hammer-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-hammer-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-hammer-v3
        alpha: 2.5
        q_filter: true

MetaWorld-peg-insert-side-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-peg-insert-side-v3
      path: demos/MetaWorld-peg-insert-side-v3_metaworld_10.npz
      env_id: MetaWorld-peg-insert-side-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-peg-insert-side-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-peg-insert-side-v3
        alpha: 2.5
        q_filter: true

MetaWorld-disassemble-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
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
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    n_steps: 3
    gamma: 0.99
    demos: &demos-disassemble-v3
      path: demos/MetaWorld-disassemble-v3_metaworld_10.npz
      env_id: MetaWorld-disassemble-v3
      <<: *scripted10
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *demos-disassemble-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *demos-disassemble-v3
        alpha: 2.5
        q_filter: true
