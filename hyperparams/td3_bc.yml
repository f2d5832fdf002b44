# TD3 initialised by behaviour cloning ("policy replacement") with critic pre-heating, the
# report's recipe: the actor is cloned from 1000 IK demonstrations (noise std 0.1) when training
# starts (sb3_demos.BCCallback), then stays frozen for 600 env steps while the critic learns
# from data the cloned actor collects with its exploration noise (sb3_demos.PreheatCallback),
# then both train, the actor with its own learning rate 1e-4 against the critic's 1e-3 (the report's
# DDPG setting; sb3_demos.ActorLearningRateCallback). Settings otherwise as hyperparams/td3.yml; departures:
# - learning_starts 0: before learning_starts SB3 acts uniformly at random, which would replace
#   the cloned actor (the pre-heating callback refuses to run otherwise);
# - a behaviour-cloning term in the actor loss on demonstration batches, weighted by |Q| / 0.5
#   (TD3+BC; sb3_demos.BCRegularizerCallback), and the actor's learning rate warmed up from 0
#   at step 600 to 1e-4 at step 1600: without them the cloned actor collapses right after
#   pre-heating (docs/benchmarks.md), as the prototype found too. TD3+BC's own weight (2.5)
#   still let it collapse on 3 of 3 pilot seeds, a larger BC weight without warm-up on 1 of 3
#   (Adam's first, sign-like steps move every weight at once);
# - BC: at most 50 epochs, batch 512, early stopping after 5 epochs without a better validation
#   loss (the demo noise sets a floor of 0.01 on the MSE; more epochs gain nothing).

ReacherPenaltySparse-v0: &td3-bc
  n_timesteps: 3000
  policy: "MlpPolicy"
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 640
  gamma: 0.99
  tau: 0.01
  learning_starts: 0
  train_freq: 1
  gradient_steps: 1
  noise_type: "normal"
  noise_std: 0.0667
  policy_kwargs: "dict(net_arch=[256, 256])"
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
    - &actor-lr
      sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 1000
        warmup_start: 600
    - sb3_demos.BCRegularizerCallback:
        alpha: 0.5
        demos: *sparse-demos

ReacherPenalty-v0:
  <<: *td3-bc
  target_policy_noise: 0.05
  target_noise_clip: 0.1
  callback:
    - sb3_demos.BCCallback:
        demos: &dense-demos
          path: demos/ReacherPenalty-v0_ik_1000.npz
          env_id: ReacherPenalty-v0
          <<: *ik-1000
        <<: *bc-fit
    - *preheat
    - *actor-lr
    - sb3_demos.BCRegularizerCallback:
        alpha: 0.5
        demos: *dense-demos

ReacherPenaltyRandomSparse-v0:
  <<: *td3-bc
  n_timesteps: 20000
  callback:
    - sb3_demos.BCCallback:
        demos: &random-sparse-demos
          path: demos/ReacherPenaltyRandomSparse-v0_ik_1000.npz
          env_id: ReacherPenaltyRandomSparse-v0
          <<: *ik-1000
        <<: *bc-fit
    - *preheat
    - *actor-lr
    - sb3_demos.BCRegularizerCallback:
        alpha: 0.5
        demos: *random-sparse-demos

ReacherPenaltyRandom-v0:
  <<: *td3-bc
  target_policy_noise: 0.05
  target_noise_clip: 0.1
  n_timesteps: 20000
  callback:
    - sb3_demos.BCCallback:
        demos: &random-dense-demos
          path: demos/ReacherPenaltyRandom-v0_ik_1000.npz
          env_id: ReacherPenaltyRandom-v0
          <<: *ik-1000
        <<: *bc-fit
    - *preheat
    - *actor-lr
    - sb3_demos.BCRegularizerCallback:
        alpha: 0.5
        demos: *random-dense-demos

# LunarLanderContinuous-v3 from Gymnasium's heuristic (50 episodes, action noise std 0.1, the
# recipe of hyperparams/td3_ddpgfd.yml's entry): rl_zoo3's own TD3 settings (hyperparams/td3.yml)
# with this file's recipe, and the demo buffer of td3_ddpgfd.yml (a quarter of every batch) too:
# - the actor cloned from the demonstrations at the start (at most 200 epochs, batch 512,
#   patience 10), learning_starts 0 (rl_zoo3's 10000 random steps would replace it);
# - 2000 env steps of critic pre-heating, then the actor's learning rate 1e-4 (rl_zoo3's 1e-3 is
#   the critic's) warmed up from 0 over 2000 steps, and the Q-filtered BC term (TD3+BC's alpha 2.5)
#   in the actor loss. In the pilot (seed 1) the actor's rate at 1e-3 and no warm-up lost the
#   cloned lander within 500 steps of the release (-201 against the clone's 283).
LunarLanderContinuous-v3:
  n_timesteps: !!float 3e5
  policy: "MlpPolicy"
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 0
  noise_type: "normal"
  noise_std: 0.1
  gradient_steps: 1
  train_freq: 1
  learning_rate: !!float 1e-3
  policy_kwargs: "dict(net_arch=[400, 300])"
  replay_buffer_class: "get_class_by_name('sb3_demos.DemoReplayBuffer')"
  replay_buffer_kwargs:
    demo_ratio: 0.25
    demos: &lander-demos
      path: demos/LunarLanderContinuous-v3_heuristic_50.npz
      env_id: LunarLanderContinuous-v3
      expert: "gymnasium.envs.box2d.lunar_lander:heuristic"
      n_episodes: 50
      noise_std: 0.1
      seed: 0
  callback:
    - sb3_demos.DemoBufferCallback
    - sb3_demos.BCCallback:
        demos: *lander-demos
        n_epochs: 200
        batch_size: 512
        patience: 10
        progress_bar: false
    - sb3_demos.PreheatCallback:
        n_steps: 2000
    - sb3_demos.ActorLearningRateCallback:
        learning_rate: !!float 1e-4
        warmup_steps: 2000
        warmup_start: 2000
    - sb3_demos.BCRegularizerCallback:
        demos: *lander-demos
        alpha: 2.5
        q_filter: true
