# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-24T01:05:29Z'
  frames: 0
  recipe_sha256: ddce1a52cb0d73900e4b6cf54f08a7cd3d4ccf69889bf4560edda1839b9a325e
  commit: 71698eedde2cfd8940c263ee219925908560bfe5-dirty
  dirty:
    files:
    - docs/robustness.md
    - results/README.md
    diff_sha256: 7a6878dfb81bbd03f88017ccab300b3f1bd3e8b74f2f812e6424d362c50be00b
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
