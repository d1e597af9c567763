name: mulch
description: Wood mulch chips, elongated and kinked so that neighbours hook into each other.
particle:
  shape: stick
  size_min_m: 0.04
  size_max_m: 0.07
  aspect_ratio: 0.35       # width / length; thickness is 0.6 of the width
  density_kg_m3: 550       # pine wood / bark, air-dry (docs/terrains.md)
  friction: 0.90           # rough wood on wood
  rolling_friction: 0.0    # Bullet's rolling friction triples the step cost (docs/simulator.md)
  restitution: 0.1
  tool_friction: 0.50      # wood on steel
  wall_friction: 0.60      # wood on plywood
  size_classes: 3
  shape_variants: 3
bed:
  fill_height_m: 0.14
coarse_graining: >-
  Chips are 4-7 cm long and 8-15 mm thick, thicker than shredded mulch (3-6 mm): thin chips would
  tunnel through each other at the 2 ms step and double the grain count.
