# The paper's twist frequency sweep (Effects of Primitive Parameters): Twist frequency at the Low amplitude (pi/12); the zero setting is the amplitude sweep's 0.
# 6 scoops per setting on each terrain (12 on slate); P-stops count as 0 volume in the sweep figure.
# Impedance control with the paper's gains; all other primitive parameters 0.
# excavate run configs/sweeps/twist_frequency.yaml --workers 2
name: sweep_twist_frequency
seed: 0
trials: 6
backend: {type: sim}
scoop: {depth_m: 0.07, drag_length_m: 0.25, attack_angle_rad: 5*pi/6}
controller: {type: impedance}
primitives: {twist_amplitude_rad: pi/12}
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
  primitives.twist_frequency_hz: [0.5, 1.0, 2.0]
