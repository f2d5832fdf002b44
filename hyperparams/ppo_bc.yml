# PPO initialised by behaviour cloning, with the report's noise base (sigma = sigma_0 +
# sigma_learned, sb3_demos.NoiseBaseActorCriticPolicy) and value pre-heating: the policy
# head is cloned from 1000 IK demonstrations when training starts, then frozen for the first 600
# env steps (the rollouts ending by then) while the value head learns. PPO settings: rollouts of
# 600 steps (the pre-heating length), 10 epochs of minibatches of 150, gamma 0.99, log_std_init
# -2 (learned std ~0.14) over a noise base of 0.05 (1.5 degrees): a good initial policy needs
# little exploration noise (the report's finding).

ReacherPenaltySparse-v0: &ppo-bc
  n_timesteps: 3000
  policy: "sb3_demos.NoiseBaseActorCriticPolicy"
  n_steps: 600
  batch_size: 150
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  policy_kwargs: "dict(noise_base=0.05, log_std_init=-2.0, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
  callback:
    - sb3_demos.BCCallback:
        demos: &sparse-demos
          path: demos/ReacherPenaltySparse-v0_ik_1000.npz
          env_id: ReacherPenaltySparse-v0
          <<: &ik-1000 {expert: ik, n_episodes: 1000, noise_std: 0.1, seed: 0}
        <<: &bc-fit {n_epochs: 50, batch_size: 512, patience: 5, progress_bar: false}
    - &preheat
      sb3_demos.PreheatCallback:
        n_steps: 600

ReacherPenalty-v0:
  <<: *ppo-bc
  callback:
    - sb3_demos.BCCallback:
        demos: &dense-demos
          path: demos/ReacherPenalty-v0_ik_1000.npz
          env_id: ReacherPenalty-v0
          <<: *ik-1000
        <<: *bc-fit
    - *preheat

ReacherPenaltyRandomSparse-v0:
  <<: *ppo-bc
  n_timesteps: 20000
  callback:
    - sb3_demos.BCCallback:
        demos: &random-sparse-demos
          path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
          env_id: ReacherPenaltyRandomSparse-v0
          <<: *ik-1000
        <<: *bc-fit
    - *preheat

ReacherPenaltyRandom-v0:
  <<: *ppo-bc
  n_timesteps: 20000
  callback:
    - sb3_demos.BCCallback:
        demos: &random-dense-demos
          path: demos/ReacherPenaltyRandom-v0_ik_1000.npz
          env_id: ReacherPenaltyRandom-v0
          <<: *ik-1000
        <<: *bc-fit
    - *preheat
