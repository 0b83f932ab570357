"""pegrl.agents."""
