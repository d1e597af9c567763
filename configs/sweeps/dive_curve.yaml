# The paper's dive curve sweep (Effects of Primitive Parameters): Dive curve s (s = 0 is plain PDS).
# 6 scoops per setting on each terrain (12 on slate); P-stops count as 0 volume in the sweep figure.
# Impedance control with the paper's gains; all other primitive parameters 0.
# excavate run configs/sweeps/dive_curve.yaml --workers 2
name: sweep_dive_curve
seed: 0
trials: 6
backend: {type: sim}
scoop: {depth_m: 0.07, drag_length_m: 0.25, attack_angle_rad: 5*pi/6}
controller: {type: impedance}
primitives: {}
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
  primitives.dive_curve: [0, 0.33, 0.66, 1.0]
