# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-18T17:43:06Z'
  frames: 0
  recipe_sha256: ee47f4068bbb3e7dbc08f0002aee1aa693458d0c76ad2a7a0d10a55a5fe5b73b
  commit: 6cfbb19f3c66483dfaf8041fcacd0d1f8a70cd94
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
