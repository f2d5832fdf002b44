# DDPG initialised by behaviour cloning ("policy replacement") with critic pre-heating, the
# report's recipe: the actor is cloned from 1000 IK demonstrations (noise std 0.1) when training
# starts (sb3_demos.BCCallback), then stays frozen for 600 env steps while the critic learns
# from data the cloned actor collects with its exploration noise (sb3_demos.PreheatCallback),
# then both train, the actor with its own learning rate 1e-4 against the critic's 1e-3 (the report's
# DDPG setting; sb3_demos.ActorLearningRateCallback). Settings otherwise as hyperparams/ddpg.yml; departures:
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

ReacherPenaltySparse-v0: &ddpg-bc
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
  <<: *ddpg-bc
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
  <<: *ddpg-bc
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
  <<: *ddpg-bc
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
