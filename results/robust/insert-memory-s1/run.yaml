# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-18T00:24:48Z'
  frames: 0
  recipe_sha256: 87075003c5be2ec76fc69424bd9be49c98a7a802083a930b8e729f5fc37b6ec2
  commit: 615cc01d66a9470b7364ce26580e18c151b02d55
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
