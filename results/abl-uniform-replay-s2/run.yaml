# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-17T21:47:44Z'
  frames: 0
  recipe_sha256: ed2b6d9bf723db8159e14207632ed0e031f591f875b6598389e3549a503681dd
  commit: fa965596df21189e835b769844ab0128fe4e81df-dirty
  dirty:
    files:
    - results/driver-log.jsonl
    diff_sha256: cb7ae3c0f55bf29004077e9d34eefc760d0fd422d162d3beb9734618197fc89c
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
