# What each training session of this run ran on (pegrl.runinfo); the recipe is config.yaml.
sessions:
- started: '2026-12-17T18:40:08Z'
  frames: 0
  recipe_sha256: ef8580c442f167b1223c7fff597e71fb9770aab359f801f3c2a6dcb8a56aec90
  commit: de922181902d75824a9bbc743f514de698dfd5d4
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
