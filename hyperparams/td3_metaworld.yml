# Vanilla TD3 on Meta-World (MetaWorld-<task> ids: IBRL's set-up, 100 env steps of 2 simulator
# steps, the sparse 0/1 reward, the episode ends on success; sb3_demos_envs.metaworld_tasks), the
# baseline of hyperparams/td3_metaworld_demos.yml and td3_metaworld_ibrl.yml, which add the
# demonstrations and nothing else. `pip install "sb3-demos[metaworld]"`.
# Settings: IBRL's where TD3 has the knob (batch 256, gamma 0.99, tau 0.01, 3-step returns,
# exploration noise std 0.1, one gradient step per 2 env steps: train_freq 2), SB3's TD3
# otherwise (target smoothing 0.2, clip 0.5, policy delay 2), with net_arch [256, 256] and
# learning rate 3e-4 (IBRL: 1e-4 with 1024-wide networks; a CPU budget) and 1000 uniformly random
# steps before learning (IBRL: 50 warm-up episodes). Not tuned.
# Budgets: the issue's, 40 000 env steps on IBRL's four tasks, 50 000 on the eight others.

MetaWorld-assembly-v3: &td3-metaworld
  n_timesteps: 40000
  policy: "MlpPolicy"
  learning_rate: !!float 3e-4
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_starts: 1000
  train_freq: 2
  gradient_steps: 1
  n_steps: 3
  noise_type: "normal"
  noise_std: 0.1
  policy_kwargs: "dict(net_arch=[256, 256])"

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
