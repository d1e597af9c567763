# The paper's swivel amplitude sweep (Effects of Primitive Parameters): Swivel amplitude at the Low frequency (0.5 Hz).
# 6 scoops per setting on each terrain (12 on slate); P-stops count as 0 volume in the sweep figure.
# Impedance control with the paper's gains; all other primitive parameters 0.
# excavate run configs/sweeps/swivel_amplitude.yaml --workers 2
name: sweep_swivel_amplitude
seed: 0
trials: 6
backend: {type: sim}
scoop: {depth_m: 0.07, drag_length_m: 0.25, attack_angle_rad: 5*pi/6}
controller: {type: impedance}
primitives: {swivel_frequency_hz: 0.5}
conditions:
  - name: pebbles
    terrain: {preset: pebbles}
  - name: gravel
    terrain: {preset: gravel}
  - name: slate
    terrain: {preset: slate}
    trials: 12
  - name: mulch
    terrain: {preset: mulch}
grid:
  primitives.swivel_amplitude_rad: [0, pi/16, pi/8, 3*pi/16]
