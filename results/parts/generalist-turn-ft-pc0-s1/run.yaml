# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T12:05:00Z'
  frames: 0
  recipe_sha256: fb940c7d93790e304735fa794f80f6cdb47eb1f7fa09fec0a04b661ab17ad394
  commit: ba1f9184ee62ec19a98f83d95dc09d1b87d0ef09-dirty
  dirty:
    files:
    - tests/test_family.py
    diff_sha256: cd361c18189f02765bf353b5bac43e35a9e0d9d00dd251e45e0d92558ca63006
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
