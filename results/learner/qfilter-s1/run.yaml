# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T10:29:37Z'
  frames: 0
  recipe_sha256: f5838d718608d2ce751f2d48a3162dfadda0978a73d4c09187d92cd09b180378
  commit: e69938fd1824fce12a43f0cd10fe555cef4338f5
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
