# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-15T08:55:58Z'
  frames: 0
  recipe_sha256: 35cadfcca8cda5c5ad608ae1e786696d555df2eaae9640a67ff0624507060cd2
  commit: 9d050239f182bb31fe4055361cec0ca5f946cf9a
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
  platform: Linux-6.18.44-fc-v1782-x86_64-with-glibc2.36
  cpu:
    model: Intel(R) Xeon(R) Processor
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
