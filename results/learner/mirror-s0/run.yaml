# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T17:56:10Z'
  frames: 0
  recipe_sha256: c7dafa9fecd4a5edd5febf0f5fdaa10bc1b5754d3ed058ac2aa50d3fe34f3dfe
  commit: 7039446b2894cae61ac74529dc76c62ed14e4b09-dirty
  dirty:
    files:
    - docs/method.md
    diff_sha256: bac13ffe0a3679177070a9f50de676aed4ec9d72e3e3787dc1aed0f143d1cde9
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
