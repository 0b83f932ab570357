"""Layer 0, the tools every layer may use: seeding, torch threads, headless GL, progress bars,
packaged resources, and job placement (local processes or Ray tasks)."""
