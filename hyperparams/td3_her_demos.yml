# TD3 + HER + demonstrations (Nair et al., 2018): sb3_demos.DemoHerReplayBuffer is SB3's HerReplayBuffer for the
# agent's episodes plus demonstration episodes kept for the whole run, a quarter of every batch
# (Nair et al. sample 128 of 1024). Demonstrations: 100 episodes of the scripted Fetch expert
# (`expert: fetch`, action noise 0.1) or of the IK expert on ReacherPenaltyGoal-v0, collected on
# the first run and cached under demos/ (relative to the working directory), relabelled with
# future goals of their own episode like the online ones (relabel_demos).
# FetchReach-v4 (run with --gym-packages gymnasium_robotics): rl_zoo3's own HER settings for
# FetchReach (its sac.yml / tqc.yml entries: gamma 0.95, learning rate 1e-3, batch 256, 1000
# learning starts, normalize, net_arch [64, 64], 20 000 steps) with TD3's Gaussian action noise
# 0.1; the vanilla run is hyperparams/td3_her.yml with the same settings.
# FetchPush-v4: the settings of its hyperparams/td3_her.yml entry (rl_zoo3's TQC settings made to
# fit 2 CPU cores, same for the vanilla run), plus the demo buffer and Nair et al.'s BC term with
# the Q-filter on the same demonstrations (sb3_demos.BCRegularizerCallback, q_filter: true),
# 500 demonstrations instead of 100: with 100 the runs peaked at 0.85-0.95 by 50 000 steps, with
# 500 they learn faster (docs/benchmarks.md, "Goal-conditioned manipulation", with the ablations
# of 100 demos and of BC initialisation + pre-heating).
# FetchPickAndPlace-v4: the FetchPush-v4 entry with its own 100 demonstrations and 100 000 steps
# (the settings of its hyperparams/td3_her.yml entry).
FetchReach-v4: &td3-her-demos-fetch
  n_timesteps: !!float 20000
  policy: "MultiInputPolicy"
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  learning_starts: 1000
  normalize: true
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[64, 64])"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoHerReplayBuffer')"
  replay_buffer_kwargs:
    goal_selection_strategy: future
    n_sampled_goal: 4
    demo_ratio: 0.25
    relabel_demos: true
    demos:
      path: demos/FetchReach-v4_fetch_100.npz
      env_id: FetchReach-v4
      expert: fetch
      n_episodes: 100
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback

FetchPush-v4:
  <<: *td3-her-demos-fetch
  n_timesteps: !!float 50000
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
  replay_buffer_kwargs:
    goal_selection_strategy: future
    n_sampled_goal: 4
    demo_ratio: 0.25
    relabel_demos: true
    demos: &push-demos
      path: demos/FetchPush-v4_fetch_500.npz
      env_id: FetchPush-v4
      expert: fetch
      n_episodes: 500
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCRegularizerCallback:
        demos: *push-demos
        alpha: 2.5
        q_filter: true

FetchPickAndPlace-v4:
  <<: *td3-her-demos-fetch
  n_timesteps: !!float 100000
  tau: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
  replay_buffer_kwargs:
    goal_selection_strategy: future
    n_sampled_goal: 4
    demo_ratio: 0.25
    relabel_demos: true
    demos: &pick-demos
      path: demos/FetchPickAndPlace-v4_fetch_100.npz
      env_id: FetchPickAndPlace-v4
      expert: fetch
      n_episodes: 100
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCRegularizerCallback:
        demos: *pick-demos
        alpha: 2.5
        q_filter: true

ReacherPenaltyGoal-v0:
  n_timesteps: 20000
  policy: "MultiInputPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  gamma: 0.95
  tau: 0.01
  learning_starts: 200
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoHerReplayBuffer')"
  replay_buffer_kwargs:
    goal_selection_strategy: future
    n_sampled_goal: 4
    demo_ratio: 0.25
    relabel_demos: true
    demos:
      path: demos/ReacherPenaltyGoal-v0_ik_100.npz
      env_id: ReacherPenaltyGoal-v0
      expert: ik
      n_episodes: 100
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback
