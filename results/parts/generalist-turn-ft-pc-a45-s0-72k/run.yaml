# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T14:27:06Z'
  frames: 0
  recipe_sha256: 1a8aae8bc98dfffbdbe4086e1b873d2f990b1293172fa1d9805c71cef3c972ba
  commit: 9cc9ded4609b6e7fbe2555994508052dd3f47cdf
  dirty:
    files: []
    diff_sha256: null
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
- started: '2026-12-25T15:18:00Z'
  frames: 36000
  recipe_sha256: 4323f9fffb696dfb34b8495215d8de426b539525260274bdd2e3218aef40a1fc
  commit: 0410d67de79bd13bca9230fa94ad307d42df620a
  dirty:
    files: []
    diff_sha256: null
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
- started: '2026-12-25T15:26:24Z'
  frames: 39600
  recipe_sha256: b48fb5fa0fe8972782f4d8d3b8b94b1859f51368be65447b6eccb703c730652f
  commit: fa230e03d6f6dea83cffe9a875b9c0de2d2825fd
  dirty:
    files: []
    diff_sha256: null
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
