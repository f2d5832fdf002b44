# TD3 with IBRL (Hu et al., 2024, "Imitation Bootstrapped Reinforcement Learning";
# sb3_demos.methods.ibrl): a frozen policy cloned from 1000 IK demonstrations (noise std 0.1) when training
# starts (sb3_demos.IBRLCallback) proposes an action beside the RL actor, and both acting and
# the TD target take the proposal with the higher min-over-critics Q (sb3_demos.IBRLTD3Policy);
# the RL actor starts from scratch and trains as TD3's does. Logs train/ibrl_act_il and
# train/ibrl_target_il, the fractions of decisions the cloned policy won. Settings otherwise as
# hyperparams/td3_ddpgfd.yml (hyperparams/td3.yml plus the demo buffer: the same demonstrations
# are half of every batch, as IBRL's reference code puts them in its replay buffer too). The cloning
# uses the BC budget of hyperparams/td3_bc.yml (at most 50 epochs, batch 512, patience 5).
# A continued run (rl_zoo3.train -i) keeps its IL policy: it is saved with the model.
# On ReacherPenaltyRandomSparse-v0 these are td3_ddpgfd.yml's settings from before its tuning
# (hyperparams/td3.yml's TD3 settings, demo_ratio 0.5): the study tuned DDPGfD alone.

ReacherPenaltySparse-v0: &td3-ibrl
  n_timesteps: 3000
  policy: "sb3_demos.IBRLTD3Policy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 100
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos: &sparse-demos
      path: demos/ReacherPenaltySparse-v0_ik_1000.npz
      env_id: ReacherPenaltySparse-v0
      <<: &ik-1000 {expert: ik, n_episodes: 1000, noise_std: 0.1, seed: 0}
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.IBRLCallback:
        demos: *sparse-demos
        <<: &bc-fit {n_epochs: 50, batch_size: 512, patience: 5, progress_bar: false}

ReacherPenaltyRandomSparse-v0:
  <<: *td3-ibrl
  n_timesteps: 20000
  replay_buffer_kwargs:
    demo_ratio: 0.5
    demos: &random-sparse-demos
      path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
      env_id: ReacherPenaltyRandomSparse-v0
      <<: *ik-1000
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.IBRLCallback:
        demos: *random-sparse-demos
        <<: *bc-fit
