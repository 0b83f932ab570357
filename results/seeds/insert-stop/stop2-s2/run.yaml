# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T17:26:05Z'
  frames: 0
  recipe_sha256: f9fb9df1d6cf2133d077b6de4d8e197717e604d274c675022ce629e0d3f84118
  commit: 7fd31590c5dea465946899ee08001022d2fce37c-dirty
  dirty:
    files:
    - recipes/insert.yaml
    - tests/test_shipped_recipe.py
    diff_sha256: e7dc72161ee3485a875e82a9c86bad39c28dd5856a6116550862150000cb02e9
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
