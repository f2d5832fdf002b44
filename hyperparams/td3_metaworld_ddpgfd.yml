# TD3 + the DDPGfD demonstration buffer on Meta-World: hyperparams/td3_metaworld.yml's settings,
# unchanged, plus a few demonstrations of Meta-World's own scripted policy (--expert metaworld,
# no noise, successful episodes only, collected and cached on the first run) kept in the buffer
# for the whole run, a quarter of every batch (sb3_demos.DemoReplayBuffer), 3-step returns on
# both parts (n_steps moves into the buffer's kwargs: SB3 ignores it with a custom buffer class).
# 3 demonstrations on IBRL's four tasks, 10 on the eight others.

MetaWorld-assembly-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-box-close-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-coffee-push-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-stick-pull-v3:
  n_timesteps: 40000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-reach-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-push-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-pick-place-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-door-open-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-drawer-open-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-hammer-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-peg-insert-side-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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

MetaWorld-disassemble-v3:
  n_timesteps: 50000
  policy: "sb3_demos.RLPDTD3Policy"
  learning_rate: !!float 1e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 5000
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
