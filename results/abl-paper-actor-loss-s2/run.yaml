# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-17T22:10:26Z'
  frames: 0
  recipe_sha256: b6f4503fb11469b355d3a7afa49637fc9d95e37c3027a66e330a2f12a5cec8cd
  commit: fa965596df21189e835b769844ab0128fe4e81df-dirty
  dirty:
    files:
    - results/driver-log.jsonl
    diff_sha256: 27de21af39498f2e905e726be38d15aa58ed141b49bed27bbc879b689c493bf4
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
