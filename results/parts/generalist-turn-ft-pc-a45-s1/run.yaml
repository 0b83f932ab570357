# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T14:51:40Z'
  frames: 0
  recipe_sha256: d4b4a6702d3de5dd2fafb93651d73e3288850baa9a8bcab4d16a648847a5fce2
  commit: 9b4392e2c248270a4c84a53fe0796a97d88292c3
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
