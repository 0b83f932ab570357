"""Layer 7, speed figures printed by `pegrl bench` (never asserted by timed tests): the
simulation and env (`env`), the learner (`learner`)."""
