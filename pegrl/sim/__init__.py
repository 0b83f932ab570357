"""pegrl.sim."""
