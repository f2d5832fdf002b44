# Vanilla TD3 on Meta-World (MetaWorld-<task> ids: IBRL's set-up, 100 env steps of 2 simulator
# steps, the sparse 0/1 reward, the episode ends on success; sb3_demos_envs.metaworld_tasks), the
# baseline of hyperparams/td3_metaworld_demos.yml (IBRL) and td3_metaworld_ddpgfd.yml, which add the
# demonstrations and nothing else. `pip install "sb3-demos[metaworld]"`.
# Settings: IBRL's (its Meta-World config and code, hengyuan-hu/ibrl) wherever SB3's TD3 has the
# knob: learning rate 1e-4, batch 256, gamma 0.99, tau 0.01, 3-step returns, exploration noise
# std 0.1, one gradient step per 2 env steps (train_freq 2), the actor updated at every critic
# update (policy_delay 1), target smoothing noise 0.1 clipped at 0.3, LayerNorm after every
# hidden layer of the two critics (sb3_demos.RLPDTD3Policy with n_critics 2 and the target's
# minimum over both, n_target_critics None: TD3's critics plus LayerNorm), 5000 steps before
# learning (IBRL's 50 warm-up episodes; vanilla acts uniformly at random there, IBRL with its IL
# policy). Departure: net_arch [256, 256] (IBRL: 1024 wide), a CPU budget. Not tuned.
# (Until 2026-12-18 these YAMLs had SB3's TD3 update, lr 3e-4, 1000 random steps and plain critics:
# the seed-1 pilots of docs/benchmarks.md, kept under benchmarks/recorded/metaworld/first_settings.)
# Budgets: the issue's, 40 000 env steps on IBRL's four tasks, 50 000 on the eight others.

MetaWorld-assembly-v3: &td3-metaworld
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
  n_steps: 3
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256], critic_layer_norm=True, n_target_critics=None)"

MetaWorld-box-close-v3:
  <<: *td3-metaworld

MetaWorld-coffee-push-v3:
  <<: *td3-metaworld

MetaWorld-stick-pull-v3:
  <<: *td3-metaworld

MetaWorld-reach-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-push-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-pick-place-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-door-open-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-drawer-open-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-hammer-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-peg-insert-side-v3:
  <<: *td3-metaworld
  n_timesteps: 50000

MetaWorld-disassemble-v3:
  <<: *td3-metaworld
  n_timesteps: 50000
