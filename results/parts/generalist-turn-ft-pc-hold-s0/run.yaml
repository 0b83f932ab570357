# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T13:11:00Z'
  frames: 0
  recipe_sha256: 8e1a497cc0dac528088026d52d753047b35d31cdfe25d279f2cb4daa3bcdbb4c
  commit: fa5f9ca300aa2b18229424597b9ec48d7b56f58e-dirty
  dirty:
    files:
    - investigations/parts/tables.py
    - tests/test_family.py
    diff_sha256: bb56637b1e28bfde2c4d4946d7c10d35050edc0b89219ce9c1cede3c28005566
  packages:
    pegrl: 0.1.0
    torch: 2.14.1
    torchrl: 0.14.1
    tensordict: 0.14.3
    mujoco: 4.0.1
    dm-control: 1.0.52
    numpy: 2.4.6
    python: 3.11.7
  platform: Linux-7.3.0-fc-v793-x86_64-with-glibc2.36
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
