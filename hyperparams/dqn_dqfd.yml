# DQfD (Hester et al., 2018) for SB3's DQN: hyperparams/dqn.yml's settings, unchanged, plus
# - the demo buffer: 50 episodes of Gymnasium's own LunarLander heuristic
#   (gymnasium.envs.box2d.lunar_lander.heuristic, collected and cached on the first run), a
#   quarter of every batch;
# - sb3_demos.DQfDCallback: the large-margin loss on the batch's demonstrations (margin 0.8,
#   weight 1), 10-step returns beside DQN's one-step loss (weight 1), L2 1e-5 (the paper's
#   values) and 5000 gradient steps on the demonstrations before the first env step.
# `pip install ".[box2d]"`.

LunarLander-v3:
  n_timesteps: !!float 1e5
  policy: "MlpPolicy"
  learning_rate: !!float 6.3e-4
  batch_size: 128
  buffer_size: 50000
  learning_starts: 0
  gamma: 0.99
  target_update_interval: 250
  train_freq: 4
  gradient_steps: -1
  exploration_fraction: 0.12
  exploration_final_eps: 0.1
  policy_kwargs: "dict(net_arch=[256, 256])"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    demos:
      path: demos/LunarLander-v3_heuristic_50.npz
      env_id: LunarLander-v3
      expert: "gymnasium.envs.box2d.lunar_lander:heuristic"
      n_episodes: 50
      noise_std: 0.0
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.DQfDCallback:
        margin: 0.8
        lambda_margin: 1.0
        lambda_n_step: 1.0
        n_steps: 10
        l2_coef: !!float 1e-5
        pretrain_steps: 5000
