# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T21:06:45Z'
  frames: 0
  recipe_sha256: d0be3d2c35e7bf195d6319bf32b6b90b0d950d0422f42fc6c01a11dbee994acb
  commit: 36fa2e9dcb0b0a1876fdd0188b9d070988d30829-dirty
  dirty:
    files:
    - docs/journal/2026-12-24-a-budget-that-stops.md
    - docs/journal/README.md
    - docs/method.md
    - docs/results.md
    diff_sha256: 5e30b8e26b6df4168b8b2e2c549505d5cbd9cd7444c97058da457566ca573356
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
