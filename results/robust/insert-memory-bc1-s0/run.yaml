# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-18T06:36:06Z'
  frames: 0
  recipe_sha256: 2e1b4fc96219897b5189d612eaa749e71d713c474c663369aba6481d30d29a57
  commit: 391cd5b843d298328b09030e8173b4c8ee047d67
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
