# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-15T21:38:59Z'
  frames: 0
  recipe_sha256: 061951bf368e757dd6125a628215768007ca670adfc3ce36dfa5dea30e67e240
  commit: 0ec4ae6063567551afed3a037e17a1fe6edb0e5e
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
  platform: Linux-6.18.44-fc-v2633-x86_64-with-glibc2.36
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
