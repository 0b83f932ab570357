"""pegrl.collection."""
