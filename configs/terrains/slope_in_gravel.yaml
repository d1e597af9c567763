name: slope_in_gravel
description: Gravel with a rigid inclined plate hidden under the surface (the paper's hidden slope).
particle:
  shape: block
  size_min_m: 0.02
  size_max_m: 0.05
  density_kg_m3: 2650      # granite / limestone aggregate (docs/terrains.md)
  friction: 0.70           # angular rock on rock (friction angle ~35 deg)
  rolling_friction: 0.0    # Bullet's rolling friction triples the step cost (docs/simulator.md)
  restitution: 0.3
  tool_friction: 0.50      # rock on steel
  wall_friction: 0.55      # rock on plywood
  size_classes: 4
  shape_variants: 3
  size_grading: equal_mass # a sieved 2-5 cm grading: as much mass in 2-3 cm grains as in 4-5 cm (docs/terrains.md)
bed:
  fill_height_m: 0.14
  compaction_passes: 0     # poured and levelled, not tamped: the paper describes preparing only its rock-in-soil bed (docs/terrains.md)
  compaction_pressure_pa: 4000  # unused without passes; kept so that the beds are those of the session-10 calibration
  pour_friction: 0.5       # poured at mu 0.5, then mu as above: packing 0.56, bulk 1490 kg/m^3, mid handbook loose crushed rock 1400-1600
  obstacles:
    - type: slope
      center_m: [0.68, 0.0, -0.07]
      size_m: [0.30, 0.50, 0.02]
      pitch_rad: -0.35     # rises along +x by 20 degrees, top edge 2 cm under the surface
coarse_graining: ""
