# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-18T13:33:58Z'
  frames: 0
  recipe_sha256: 745a871cfa14377fa55eb5f073a1d576d58285e5bdc4e918f9facc96cc9eed37
  commit: 1dd6ddeba14ffeb4663c1d3b10de46d560eda7cf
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
  platform: Linux-6.18.44-fc-v2836-x86_64-with-glibc2.36
  cpu:
    model: Intel(R) Xeon(R) Processor @ 2.00GHz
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
- started: '2026-12-18T15:21:11Z'
  frames: 22050
  recipe_sha256: 745a871cfa14377fa55eb5f073a1d576d58285e5bdc4e918f9facc96cc9eed37
  commit: 1dd6ddeba14ffeb4663c1d3b10de46d560eda7cf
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
  platform: Linux-6.18.44-fc-v2836-x86_64-with-glibc2.36
  cpu:
    model: Intel(R) Xeon(R) Processor @ 2.00GHz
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
- started: '2026-12-18T16:43:56Z'
  frames: 25650
  recipe_sha256: 745a871cfa14377fa55eb5f073a1d576d58285e5bdc4e918f9facc96cc9eed37
  commit: 1dd6ddeba14ffeb4663c1d3b10de46d560eda7cf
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
  platform: Linux-6.18.44-fc-v2836-x86_64-with-glibc2.36
  cpu:
    model: Intel(R) Xeon(R) Processor @ 2.00GHz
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
