# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-17T17:45:38Z'
  frames: 0
  recipe_sha256: a63f759fbe886a5382202efcd26d904723e81fec01f52955f8b73b9f19639fe6
  commit: fa965596df21189e835b769844ab0128fe4e81df-dirty
  dirty:
    files:
    - results/driver-log.jsonl
    diff_sha256: f25377e0d0b9bb6ef508a0463bf1de36ef4212c916190507641df91983acf2c9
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
- started: '2026-12-17T18:46:10Z'
  frames: 0
  recipe_sha256: a63f759fbe886a5382202efcd26d904723e81fec01f52955f8b73b9f19639fe6
  commit: fa965596df21189e835b769844ab0128fe4e81df-dirty
  dirty:
    files:
    - results/driver-log.jsonl
    diff_sha256: 7021037c7f5b146e5400087e488c3c9276938f34cbe9317c17c69017fa110829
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
