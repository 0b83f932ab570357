# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-25T05:53:58Z'
  frames: 0
  recipe_sha256: 07f52319af81a6ff5dce021dc1c352d31756351b143638587a329da6bd2314b1
  commit: e1b9c07015f39861f860fec278c8e2627233cc04-dirty
  dirty:
    files:
    - pegrl/config/phases.py
    - pegrl/config/validation.py
    - pegrl/sim/guide.py
    - pegrl/sim/phases.py
    diff_sha256: b610e94a243798704da6f18610619ef93e3fa1253a2d5234b1706b3d302527c6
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
