name: pebbles
description: Rounded river pebbles, 3-8 mm in the paper; simulated as 20-28 mm spheres (coarse-grained).
particle:
  shape: sphere
  size_min_m: 0.020
  size_max_m: 0.028
  density_kg_m3: 2650      # quartz / granite grains (docs/terrains.md)
  friction: 0.40           # smooth rounded stone on stone
  rolling_friction: 0.0    # Bullet's rolling friction triples the step cost (docs/simulator.md)
  restitution: 0.3
  tool_friction: 0.40      # stone on steel
  wall_friction: 0.45      # stone on plywood
  size_classes: 3
  shape_variants: 1
bed:
  fill_height_m: 0.14
coarse_graining: >-
  Diameters are scaled about 4x (3-8 mm to 20-28 mm) so that the simulated patch holds ~700
  grains instead of ~40000; friction and rolling resistance are the real material's, so the bed keeps
  the low angle of repose and free flow of rounded pebbles.
