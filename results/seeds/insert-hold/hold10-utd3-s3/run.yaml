# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T14:56:39Z'
  frames: 0
  recipe_sha256: 3ede37298f65e5572549e7b2b86bfb1fc5c19ecd3285e58a232391ab1be019da
  commit: 9f0ee2be05fa8cf1b2fecb47b213804477317e09-dirty
  dirty:
    files:
    - docs/method.md
    - pegrl/config/phases.py
    - pegrl/config/validation.py
    - pegrl/policies/formats.py
    - pegrl/sim/phases.py
    - pegrl/sim/tasks.py
    - tests/test_export_formats.py
    diff_sha256: 2a094762a4d6c916a12b0b1cafa210a5a98a9b248e9be2bb0acc6124fdc19420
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
