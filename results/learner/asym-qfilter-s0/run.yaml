# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T09:18:50Z'
  frames: 0
  recipe_sha256: 715cc1a983531e1a855750716be60a2e5754d3cf35fa3b68fd142c36393fe2c0
  commit: 81056ed7e67877d52dc18a34061f55a1e26c6fef-dirty
  dirty:
    files:
    - docs/method.md
    diff_sha256: 02e9ce6922db0c00d57f11386cf3c2031eea69b1763bd8ae0a80fed3be326984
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
