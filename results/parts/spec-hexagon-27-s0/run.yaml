# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T01:01:27Z'
  frames: 0
  recipe_sha256: d737e541e394b4de6473886daaeea3866af8af1010110d9a6298be74caf55a40
  commit: 3c4ff129d71c044e37c6c213a5ba456a8f670d22-dirty
  dirty:
    files:
    - docs/parts.md
    diff_sha256: 5bc7eaad1a506bd9bf369068fdde511220cf84570306ac060590807f76220d7d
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
