# The paper's Table "Performance comparison of control methods across test terrains", as data.
# Every number exactly as printed (volume mean ± std in cm³, P-stop rate %, completion %).
# excavate report RUN_DIR... --reference configs/reference/paper_table.yaml   (docs/report.md)
source:
  paper: >-
    Franceschini, Thangeda, Ornik, Hauser: Autonomous Excavation of Challenging Terrain using
    Oscillatory Primitives and Adaptive Impedance Control
  file: oscillatory-primitives-raic.tex
  table: Performance comparison of control methods across test terrains
  label: tab:performance_comparison
  note: >-
    Hardware (UR5e). Volume: measured volume, P-stopped scoops included with what they held.
    "In each study we perform 12 (30 on slate for verification purposes) scoops per terrain in
    batches of 2 pre-defined penetration points."
# Scoops behind each cell: the P-stop rate's binomial interval uses them.
scoops: 12
scoops_per_material: {slate: 30}
cells:
  - {method: impedance_pds, material: pebbles, volume_cm3_mean: 134.5, volume_cm3_std: 24.4, pstop_rate_pct: 25, completion_pct: 85}
  - {method: impedance_pds, material: gravel, volume_cm3_mean: 4.0, volume_cm3_std: 4.7, pstop_rate_pct: 100, completion_pct: 21}
  - {method: impedance_pds, material: slate, volume_cm3_mean: 12.3, volume_cm3_std: 3.2, pstop_rate_pct: 100, completion_pct: 27}
  - {method: impedance_pds, material: mulch, volume_cm3_mean: 119.0, volume_cm3_std: 67.0, pstop_rate_pct: 25, completion_pct: 85}
  - {method: impedance_primitives, material: pebbles, volume_cm3_mean: 142.0, volume_cm3_std: 11.5, pstop_rate_pct: 0, completion_pct: 100}
  - {method: impedance_primitives, material: gravel, volume_cm3_mean: 38.7, volume_cm3_std: 44.3, pstop_rate_pct: 66, completion_pct: 51}
  - {method: impedance_primitives, material: slate, volume_cm3_mean: 45.6, volume_cm3_std: 59.8, pstop_rate_pct: 66, completion_pct: 52}
  - {method: impedance_primitives, material: mulch, volume_cm3_mean: 106.4, volume_cm3_std: 66.6, pstop_rate_pct: 17, completion_pct: 89}
  - {method: raic_pds, material: pebbles, volume_cm3_mean: 140.0, volume_cm3_std: 15.3, pstop_rate_pct: 8, completion_pct: 95}
  - {method: raic_pds, material: gravel, volume_cm3_mean: 18.7, volume_cm3_std: 26.0, pstop_rate_pct: 50, completion_pct: 65}
  - {method: raic_pds, material: slate, volume_cm3_mean: 17.6, volume_cm3_std: 18.8, pstop_rate_pct: 50, completion_pct: 64}
  - {method: raic_pds, material: mulch, volume_cm3_mean: 135.7, volume_cm3_std: 59.9, pstop_rate_pct: 0, completion_pct: 100}
  - {method: raic_primitives, material: pebbles, volume_cm3_mean: 143.8, volume_cm3_std: 9.2, pstop_rate_pct: 0, completion_pct: 100}
  - {method: raic_primitives, material: gravel, volume_cm3_mean: 62.5, volume_cm3_std: 31.9, pstop_rate_pct: 8, completion_pct: 94}
  - {method: raic_primitives, material: slate, volume_cm3_mean: 68.6, volume_cm3_std: 35.7, pstop_rate_pct: 7, completion_pct: 95}
  - {method: raic_primitives, material: mulch, volume_cm3_mean: 97.0, volume_cm3_std: 52.3, pstop_rate_pct: 8, completion_pct: 95}
