# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-18T21:54:07Z'
  frames: 0
  recipe_sha256: 59dd7e3c6c02bd8a1a1ecc91edf60f66bb481b6181d9b3df75b37a248de880e1
  commit: 47eb493d8a67f25dcdd30f129dde996f8f2a311e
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
  platform: Linux-6.18.44-fc-v3296-x86_64-with-glibc2.36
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
