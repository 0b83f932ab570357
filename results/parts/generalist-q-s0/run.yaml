# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T02:46:20Z'
  frames: 0
  recipe_sha256: 0ca6824b7d8cfd959de858214b646af6ec0a4036d875378ca3802410c0007f0a
  commit: b57808ae9aa83f36ac010a4719046b2955459f80-dirty
  dirty:
    files:
    - docs/method.md
    - docs/parts.md
    - tests/test_family.py
    diff_sha256: f86830e499f686cb2636681141b87e3da8bdbc8722136f870adfaead0dceaf76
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
