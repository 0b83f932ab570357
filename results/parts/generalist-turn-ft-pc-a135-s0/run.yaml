# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T14:51:40Z'
  frames: 0
  recipe_sha256: fed3209c81fbea8da203bf56c9f363631405773f1265fe9c5c4f374ac607bae3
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
