# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T21:17:10Z'
  frames: 0
  recipe_sha256: ed5e3d278c869d51b6224b7adf75f4016ecb4737d02d1b44cde35dba7b12127c
  commit: 36fa2e9dcb0b0a1876fdd0188b9d070988d30829-dirty
  dirty:
    files:
    - README.md
    - docs/journal/2026-12-24-a-budget-that-stops.md
    - docs/journal/README.md
    - docs/method.md
    - docs/results.md
    - docs/robustness.md
    - results/README.md
    - tests/test_readme_promises.py
    - tests/test_shipped_figures.py
    diff_sha256: 05b4455ae3faa39a6a96d74438b57dcad33bc8a0f7d802ed0b0889431af00e7c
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
