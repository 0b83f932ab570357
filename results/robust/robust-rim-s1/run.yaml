# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-15T10:45:49Z'
  frames: 0
  recipe_sha256: 5f43132dbe072813f15bfada9ace47e70c3b7b9f01e0bb176febbd37a4005413
  commit: a5283ec5d985cb76a06702cb784368e6090c927a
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
