name: soft_soil
description: Loose, slightly cohesive soil, coarse-grained to 2-2.8 cm spheres.
particle:
  shape: sphere
  size_min_m: 0.02
  size_max_m: 0.028
  density_kg_m3: 2650      # mineral soil solids (docs/terrains.md)
  friction: 0.80           # high: stands in for the strength that cohesion adds
  rolling_friction: 0.0    # Bullet's rolling friction triples the step cost (docs/simulator.md)
  restitution: 0.1
  tool_friction: 0.45
  wall_friction: 0.5
  size_classes: 3
  shape_variants: 1
bed:
  fill_height_m: 0.14
  compaction_passes: 1
  compaction_pressure_pa: 1000
coarse_graining: >-
  Soil grains (< 2 mm) are represented by 2-2.8 cm spheres; there is no cohesion force (the backend
  has none); high friction gives the bed a steeper repose than pebbles.
