name: slate
description: Flat slate chips, 2.5-5 cm across, as flat boxes.
particle:
  shape: plate
  size_min_m: 0.025
  size_max_m: 0.05
  aspect_ratio: 0.3        # thickness / length (thicker than real chips, see coarse_graining)
  density_kg_m3: 2750      # slate (docs/terrains.md)
  friction: 0.55           # slate on slate along cleavage faces
  rolling_friction: 0.0    # Bullet's rolling friction triples the step cost (docs/simulator.md)
  restitution: 0.25
  tool_friction: 0.45
  wall_friction: 0.5
  size_classes: 4
  shape_variants: 3
bed:
  fill_height_m: 0.14
  compaction_passes: 2     # the box is levelled and tamped (a loose pour of flat chips bridges)
  compaction_pressure_pa: 4000  # a light hand tamper: ~45 kg on the 0.5 x 0.22 m patch
  pour_friction: 0.3       # poured and tamped at mu 0.3, then mu as above: packing 0.55, bulk 1460 kg/m^3 (handbook loose crushed rock 1400-1600)
coarse_graining: >-
  Chips are 2.5-5 cm long and 0.3 of their length thick (real chips: 2-5 cm, ~0.1-0.2): thinner plates need
  twice the grains and a smaller time step to avoid tunnelling.
