# The paper's whole ablation Table: 4 methods x 4 terrains, 12 scoops each (30 on slate).
# excavate run configs/paper_ablation.yaml --workers 2
name: paper_ablation
seed: 0
trials: 12
backend: {type: sim}
scoop:
  start_points_m: [[0.40, -0.08], [0.40, 0.08]]
  depth_m: 0.07
  drag_length_m: 0.25
  attack_angle_rad: 5*pi/6
limits: {force_n: 60, torque_nm: 10}
conditions:
  - name: impedance_pds.pebbles
    method: impedance_pds
    terrain: {preset: pebbles}
    controller: {type: impedance}
  - name: impedance_primitives.pebbles
    method: impedance_primitives
    terrain: {preset: pebbles}
    controller: {type: impedance}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: raic_pds.pebbles
    method: raic_pds
    terrain: {preset: pebbles}
    controller: {type: raic}
  - name: raic_primitives.pebbles
    method: raic_primitives
    terrain: {preset: pebbles}
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: impedance_pds.gravel
    method: impedance_pds
    terrain: {preset: gravel}
    controller: {type: impedance}
  - name: impedance_primitives.gravel
    method: impedance_primitives
    terrain: {preset: gravel}
    controller: {type: impedance}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: raic_pds.gravel
    method: raic_pds
    terrain: {preset: gravel}
    controller: {type: raic}
  - name: raic_primitives.gravel
    method: raic_primitives
    terrain: {preset: gravel}
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: impedance_pds.slate
    method: impedance_pds
    trials: 30
    terrain: {preset: slate}
    controller: {type: impedance}
  - name: impedance_primitives.slate
    method: impedance_primitives
    trials: 30
    terrain: {preset: slate}
    controller: {type: impedance}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: raic_pds.slate
    method: raic_pds
    trials: 30
    terrain: {preset: slate}
    controller: {type: raic}
  - name: raic_primitives.slate
    method: raic_primitives
    trials: 30
    terrain: {preset: slate}
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: impedance_pds.mulch
    method: impedance_pds
    terrain: {preset: mulch}
    controller: {type: impedance}
  - name: impedance_primitives.mulch
    method: impedance_primitives
    terrain: {preset: mulch}
    controller: {type: impedance}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: raic_pds.mulch
    method: raic_pds
    terrain: {preset: mulch}
    controller: {type: raic}
  - name: raic_primitives.mulch
    method: raic_primitives
    terrain: {preset: mulch}
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
