# One hole-search policy for the part family (docs/turning.md, "A search generalist"): the
# shipped search recipe with every episode's part drawn from the 8 training parts
# (`pegrl parts`). The observation is the search phase's (px, py, pz and the force) for
# every part; the peg keeps the yaw it starts with (0 here), and the search ends at the
# chamfer, where the insert policy takes over. Same budget as the shipped search.
# Train: `pegrl train recipes/experiments/search-family.yaml seed=S name=search-family-sS`.
base: ../search.yaml
name: search-family
sim:
  parts: [round-25, round-15, square-20, square-35, rectangle-24x12, rectangle-36x18,
          hexagon-14, hexagon-27]
