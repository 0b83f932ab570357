# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T15:10:48Z'
  frames: 0
  recipe_sha256: ae6e45eaabe52bdc36feaac159ac2c6eb2ac4ec89ddbfc13b32b9d133afb3f39
  commit: d9fe2077b1ad3e9853f63bd648fead6ea0d6b44c-dirty
  dirty:
    files:
    - recipes/insert.yaml
    diff_sha256: d3af15423a337c9dd376c3ff73cbd5b0150f1f9b571e1d6ec3cb0a8f7a2f90a8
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
