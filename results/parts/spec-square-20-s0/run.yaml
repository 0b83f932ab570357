# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T23:46:47Z'
  frames: 0
  recipe_sha256: 7af2aeadd5e16104b320dd9945d9feda2feda63374cca81e59bb7c24ab0b95bf
  commit: 4fad3024e919b35777c8c790ec13c82b552c2aed-dirty
  dirty:
    files:
    - pegrl/agents/networks.py
    - pegrl/agents/pretrain.py
    - pegrl/agents/updater.py
    - pegrl/bench/learner.py
    - pegrl/collection/replay.py
    - pegrl/config/phases.py
    - pegrl/config/schema.py
    - pegrl/config/validation.py
    - pegrl/envs/assembly.py
    - pegrl/envs/chain.py
    - pegrl/envs/composer_env.py
    - pegrl/envs/guide_policy.py
    - pegrl/evaluation/bound.py
    - pegrl/gym.py
    - pegrl/policies/formats.py
    - pegrl/policies/sources.py
    - pegrl/sim/guide.py
    - pegrl/sim/phases.py
    - pegrl/sim/tasks.py
    - pegrl/train/loop.py
    - recipes/insert.yaml
    - recipes/paper/insert.yaml
    diff_sha256: 15cec751a1510e29b12cfc3f855820a26a1b9023c234d9c1e500affe88b95373
  packages:
    pegrl: 0.1.0
    torch: 2.14.1
    torchrl: 0.14.1
    tensordict: 0.14.3
    mujoco: 4.0.1
    dm-control: 1.0.52
    numpy: 2.4.6
    python: 3.11.7
  platform: Linux-6.18.44-fc-v5725-x86_64-with-glibc2.36
  cpu:
    model: AMD EPYC
    cores: 2
    usable: 2
    capability: AVX512
  threads:
    torch_intra_op: 2
    torch_inter_op: 2
    train: 1
    pretrain: 1
    eval: 1
    env: {}
