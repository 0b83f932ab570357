"""Layer 1, a run on disk: its folder (`folder`: checkpoints, metrics, atomic writes), what it
ran on (`info`: run.yaml, sessions, `pegrl runs diff`) and its small files kept in the
repository's `results/` (`results`)."""
