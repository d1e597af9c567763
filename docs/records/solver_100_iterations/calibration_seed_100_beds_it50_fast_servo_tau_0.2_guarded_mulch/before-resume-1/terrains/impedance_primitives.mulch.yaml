name: mulch
description: Wood mulch chips, elongated and kinked so that neighbours hook into each
  other.
particle:
  shape: stick
  size_min_m: 0.04
  size_max_m: 0.07
  aspect_ratio: 0.35
  density_kg_m3: 550.0
  friction: 0.9
  rolling_friction: 0.0
  spinning_friction: 0.0
  restitution: 0.1
  tool_friction: 0.5
  wall_friction: 0.6
  size_classes: 3
  shape_variants: 3
  size_grading: null
bed:
  fill_height_m: 0.14
  compaction_passes: 0
  cohesion_n: 0.0
  compaction_pressure_pa: 1500.0
  pour_friction: null
  obstacles: []
coarse_graining: 'Chips are 4-7 cm long and 8-15 mm thick, thicker than shredded mulch
  (3-6 mm): thin chips would tunnel through each other at the 2 ms step and double
  the grain count.'
