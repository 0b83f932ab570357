# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T11:03:26Z'
  frames: 0
  recipe_sha256: b64058a43538ca9c14bc659f529d0956baf5dc9d3683bba15b70a1f257fae5dd
  commit: 42427c589f680f4b441dd6dbb213b392b15b5308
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
- started: '2026-12-25T15:18:01Z'
  frames: 36000
  recipe_sha256: 33b3413c8998f4346d15f85c400ab0ca9fb53468a004147b85852b31658c90a6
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
  frames: 39150
  recipe_sha256: bc7b8daffa43886375aa0fe34a09c8b4b23c7b92e040600745a70f33ef6a060d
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
