name: rock_in_soil
description: Soft soil over a large fixed rock, lightly compacted (the paper's hidden boulder).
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
  obstacles:
    - type: rock
      center_m: [0.56, 0.0, -0.13]
      radius_m: 0.12       # top 1 cm under the surface; both start points (y = +-0.08) meet it
coarse_graining: >-
  As soft_soil: 2-2.8 cm spheres with high friction, no cohesion force.
