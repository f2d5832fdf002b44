# SAC + HER + demonstrations (Nair et al., 2018): the settings of hyperparams/sac_her.yml, entry by
# entry, with sb3_demos.DemoHerReplayBuffer (a quarter of every batch from 100 episodes
# (500 on FetchPush-v4, as in hyperparams/td3_her_demos.yml) of the scripted Fetch expert, or of the IK expert on ReacherPenaltyGoal-v0, action noise 0.1,
# collected on the first run and cached under demos/, relabelled with future goals of their own
# episode) and, on FetchPush-v4 and FetchPickAndPlace-v4, Nair et al.'s BC term with the Q-filter
# (sb3_demos.BCRegularizerCallback, q_filter: true; SAC's deterministic action and its first
# critic for Q), as hyperparams/td3_her_demos.yml does for TD3. Not yet measured on the Fetch tasks
# (the TD3 entries are: docs/benchmarks.md).
ReacherPenaltyGoal-v0:
  n_timesteps: 20000
  policy: "MultiInputPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  gamma: 0.95
  tau: 0.01
  learning_starts: 200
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
      <<: &demo-recipe {expert: ik, n_episodes: 100, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback

FetchReach-v4: &sac-her-demos-fetch
  n_timesteps: !!float 20000
  policy: "MultiInputPolicy"
  buffer_size: 1000000
  ent_coef: "auto"
  batch_size: 256
  gamma: 0.95
  learning_rate: !!float 1e-3
  learning_starts: 1000
  normalize: true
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
      <<: &fetch-recipe {expert: fetch, n_episodes: 100, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback

FetchPush-v4:
  <<: *sac-her-demos-fetch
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
      <<: *fetch-recipe
      n_episodes: 500
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCRegularizerCallback:
        demos: *push-demos
        alpha: 2.5
        q_filter: true

FetchPickAndPlace-v4:
  <<: *sac-her-demos-fetch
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
      <<: *fetch-recipe
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCRegularizerCallback:
        demos: *pick-demos
        alpha: 2.5
        q_filter: true
