# The best demonstration method found here on Meta-World (docs/benchmarks.md, "Meta-World"): IBRL
# (Hu et al., 2024) as implemented here (sb3_demos.IBRLTD3Policy, sb3_demos.IBRLCallback), ahead of
# the DDPGfD demo buffer (td3_metaworld_ddpgfd.yml), the clone start (td3_metaworld_bc.yml) and
# vanilla TD3 (td3_metaworld.yml) on IBRL's four tasks from 3 demonstrations.
# It is hyperparams/td3_metaworld_ddpgfd.yml (td3_metaworld.yml's settings plus the same demo
# buffer) plus a frozen policy cloned from the same demonstrations that proposes an action beside
# the RL actor; the TD target takes the proposal the critics value more, and acting takes the RL
# proposal only where the critics value it at least 0.02 above the IL one (act_margin=0.02, a
# departure from IBRL's plain rule: with the 0/1 reward one step of delay costs about 0.01 of value,
# and without the margin the critics hand states to an RL actor that cannot finish them; trained with
# it, the eight 10-demonstration tasks' mean final success goes from 0.63 to 0.77 over 24 runs, IBRL's
# four from 0.20 to 0.21 over 20; docs/benchmarks.md, "Meta-World"). The cloning
# uses every demonstration (no validation split: 3 episodes) for 1000 epochs (one batch each).
# The IL policy also acts for the warm-up, the 5000 steps before learning_starts (warmup: il,
# deterministic, no noise: IBRL's 50 warm-up episodes; vanilla acts at random there). From then on
# the exploration noise goes on the RL actor's proposal before the selection, so an IL action that
# wins is executed as it is (il_noise: false, IBRL's own acting; the 3-demonstration clone falls from
# 0.55 to 0.05 success with noise std 0.1 on its actions). The critics
# have LayerNorm, as IBRL's Meta-World critics do (IBRLTD3Policy's critic_layer_norm). Departure
# from IBRL: the 3 demonstrations are a quarter of every batch (the demo buffer of
# td3_metaworld_ddpgfd.yml), where IBRL preloads them into its replay at their natural share.

MetaWorld-assembly-v3:
  n_timesteps: 40000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-assembly-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-box-close-v3:
  n_timesteps: 40000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-box-close-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-coffee-push-v3:
  n_timesteps: 40000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-coffee-push-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-stick-pull-v3:
  n_timesteps: 40000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-stick-pull-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-reach-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-reach-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-push-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-push-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-pick-place-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-pick-place-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-door-open-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-door-open-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-drawer-open-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-drawer-open-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-hammer-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-hammer-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-peg-insert-side-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-peg-insert-side-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false

MetaWorld-disassemble-v3:
  n_timesteps: 50000
  policy: "sb3_demos.IBRLTD3Policy"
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
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None, act_margin=0.02)"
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
    - sb3_demos.IBRLCallback:
        demos: *demos-disassemble-v3
        n_epochs: 1000
        validation_fraction: 0.0
        progress_bar: false
        warmup: il
        il_noise: false
