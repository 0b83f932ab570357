"""pegrl.envs."""
