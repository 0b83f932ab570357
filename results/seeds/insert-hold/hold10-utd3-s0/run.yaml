# What each training session of this run ran on (pegrl.runs.info); the recipe is config.yaml.
sessions:
- started: '2026-12-24T14:38:59Z'
  frames: 0
  recipe_sha256: d0ece0d6d8a8c9108445ad6b820c2afd410767ccd32d732df439bb679d6445a5
  commit: 9f0ee2be05fa8cf1b2fecb47b213804477317e09-dirty
  dirty:
    files:
    - pegrl/config/phases.py
    - pegrl/config/validation.py
    - pegrl/sim/phases.py
    - pegrl/sim/tasks.py
    diff_sha256: e5770a975d544b17bd753b07cf8c48486246aa91330f01a4b3ae11686eaac44f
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
