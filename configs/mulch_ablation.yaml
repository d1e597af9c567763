# The paper's ablation on mulch: {impedance, RAIC} x {PDS, best primitives},
# 12 scoops per method over two pre-defined penetration points (paper: Ablation studies).
# Gains: K = 750 N/m, 80 Nm/rad; B = 330 Ns/m, 12 Nms/rad. P-stop at 60 N / 10 Nm.
# "Best primitives" (paper: parameter tuning section): medium-high swivel amplitude at the low
# frequency, a small twist at the low frequency, and the dive curve.
# excavate run configs/mulch_ablation.yaml --workers 2
name: mulch_ablation
seed: 0
trials: 12
backend: {type: sim}
terrain: {preset: mulch}
scoop:
  start_points_m: [[0.40, -0.08], [0.40, 0.08]]
  depth_m: 0.07
  drag_length_m: 0.25
  attack_angle_rad: 5*pi/6
controller: {type: impedance, stiffness_linear_n_m: 750, stiffness_rotational_nm_rad: 80, damping_linear_ns_m: 330, damping_rotational_nms_rad: 12}
limits: {force_n: 60, torque_nm: 10}
conditions:
  - name: impedance_pds
    controller: {type: impedance}
  - name: impedance_primitives
    controller: {type: impedance}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
  - name: raic_pds
    controller: {type: raic, f_max_n: 60, t_max_nm: 10}
  - name: raic_primitives
    controller: {type: raic, f_max_n: 60, t_max_nm: 10}
    primitives: {swivel_amplitude_rad: 3*pi/16, swivel_frequency_hz: 0.5, twist_amplitude_rad: pi/12, twist_frequency_hz: 0.5, dive_curve: 0.66}
