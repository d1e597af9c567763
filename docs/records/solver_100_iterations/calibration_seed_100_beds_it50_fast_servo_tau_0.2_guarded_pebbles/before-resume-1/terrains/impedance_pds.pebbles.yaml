name: pebbles
description: Rounded river pebbles, 3-8 mm in the paper; simulated as 20-28 mm spheres
  (coarse-grained).
particle:
  shape: sphere
  size_min_m: 0.02
  size_max_m: 0.028
  aspect_ratio: 1.0
  density_kg_m3: 2650.0
  friction: 0.4
  rolling_friction: 0.0
  spinning_friction: 0.0
  restitution: 0.3
  tool_friction: 0.4
  wall_friction: 0.45
  size_classes: 3
  shape_variants: 1
  size_grading: null
bed:
  fill_height_m: 0.14
  compaction_passes: 0
  cohesion_n: 0.0
  compaction_pressure_pa: 1500.0
  pour_friction: null
  obstacles: []
coarse_graining: Diameters are scaled about 4x (3-8 mm to 20-28 mm) so that the simulated
  patch holds ~700 grains instead of ~40000; friction and rolling resistance are the
  real material's, so the bed keeps the low angle of repose and free flow of rounded
  pebbles.
