terrain:
  preset: pebbles
  overrides: {}
scoop:
  start_points_m:
  - - 0.4
    - -0.08
  - - 0.4
    - 0.08
  start_jitter_m: 0.01
  surface_z_m: 0.0
  heading_rad: 0.0
  depth_m: 0.07
  drag_length_m: 0.25
  attack_angle_rad: 2.6179938779914944
  closing_angle_rad: 0.0
  lift_height_m: 0.1
  penetrate_speed_m_s: 0.04
  drag_speed_m_s: 0.05
  scoop_duration_s: 1.5
  lift_speed_m_s: 0.05
primitives:
  swivel_amplitude_rad: 0.0
  swivel_frequency_hz: 0.5
  twist_amplitude_rad: 0.0
  twist_frequency_hz: 0.5
  dive_curve: 0.0
controller:
  type: impedance
  stiffness_linear_n_m: 750.0
  stiffness_rotational_nm_rad: 80.0
  damping_linear_ns_m: 330.0
  damping_rotational_nms_rad: 12.0
  mass_linear_kg: 1.0
  inertia_rotational_kg_m2: 1.0
limits:
  force_n: 60.0
  torque_nm: 10.0
name: paper_ablation
description: ''
seed: 100
trials: 3
backend:
  type: sim
  physics_step_s: 0.002
  gui: false
  bed_variants: 4
  first_bed_variant: 0
  box_center_xy_m:
  - 0.55
  - 0.0
  wrench_noise_force_n: 0.0
  wrench_noise_torque_nm: 0.0
  wrench_filter_cutoff_hz: null
  solver_iterations: 100
  bed_solver_iterations: 50
  contact_breaking_threshold_m: 0.002
  friction_anchors: true
  friction_erp: 0.8
  warm_starting_factor: 0.1
  engine_preset: tuned
  static_bodies: rigid
  activation_radius_m: 0.2
  scoop_wall_height_m: 0.04
  scoop_wall_front_height_m: 0.0
  joint_position_gain: 0.3
  joint_velocity_gain: 1.0
  servo_lookahead_s: 0.03
  servo_gain: 2000.0
  joint_stiffness_nm_per_rad:
  - 50000.0
  - 50000.0
  - 50000.0
  - 6100.0
  - 6100.0
  - 6100.0
  joint_compliance_response_s: 0.02
  pstop_debounce_s: 0.01
  pstop_load_time_constant_s: 0.2
  approach_height_m: 0.03
  approach_speed_m_s: 0.1
  approach_stop_force_n: 5.0
  restore_relax_s: 0.2
  prepare_hold_s: 0.1
  withdraw_speed_m_s: 0.05
  withdraw_settle_s: 0.3
  bed_margin_m: 0.2
  bed_grid_m: 0.02
  max_bed_particles: 4000
  settle_max_s: 4.0
  settle_speed_m_s: 0.01
  heightmap_cell_m: 0.005
conditions:
- terrain:
    preset: pebbles
    overrides: {}
  scoop:
    start_points_m:
    - - 0.4
      - -0.08
    - - 0.4
      - 0.08
    start_jitter_m: 0.01
    surface_z_m: 0.0
    heading_rad: 0.0
    depth_m: 0.07
    drag_length_m: 0.25
    attack_angle_rad: 2.6179938779914944
    closing_angle_rad: 0.0
    lift_height_m: 0.1
    penetrate_speed_m_s: 0.04
    drag_speed_m_s: 0.05
    scoop_duration_s: 1.5
    lift_speed_m_s: 0.05
  primitives:
    swivel_amplitude_rad: 0.0
    swivel_frequency_hz: 0.5
    twist_amplitude_rad: 0.0
    twist_frequency_hz: 0.5
    dive_curve: 0.0
  controller:
    type: impedance
    stiffness_linear_n_m: 750.0
    stiffness_rotational_nm_rad: 80.0
    damping_linear_ns_m: 330.0
    damping_rotational_nms_rad: 12.0
    mass_linear_kg: 1.0
    inertia_rotational_kg_m2: 1.0
  limits:
    force_n: 60.0
    torque_nm: 10.0
  name: impedance_pds.pebbles
  description: ''
  method: impedance_pds
  trials: null
  grid_point: {}
- terrain:
    preset: pebbles
    overrides: {}
  scoop:
    start_points_m:
    - - 0.4
      - -0.08
    - - 0.4
      - 0.08
    start_jitter_m: 0.01
    surface_z_m: 0.0
    heading_rad: 0.0
    depth_m: 0.07
    drag_length_m: 0.25
    attack_angle_rad: 2.6179938779914944
    closing_angle_rad: 0.0
    lift_height_m: 0.1
    penetrate_speed_m_s: 0.04
    drag_speed_m_s: 0.05
    scoop_duration_s: 1.5
    lift_speed_m_s: 0.05
  primitives:
    swivel_amplitude_rad: 0.5890486225480862
    swivel_frequency_hz: 0.5
    twist_amplitude_rad: 0.2617993877991494
    twist_frequency_hz: 0.5
    dive_curve: 0.66
  controller:
    type: impedance
    stiffness_linear_n_m: 750.0
    stiffness_rotational_nm_rad: 80.0
    damping_linear_ns_m: 330.0
    damping_rotational_nms_rad: 12.0
    mass_linear_kg: 1.0
    inertia_rotational_kg_m2: 1.0
  limits:
    force_n: 60.0
    torque_nm: 10.0
  name: impedance_primitives.pebbles
  description: ''
  method: impedance_primitives
  trials: null
  grid_point: {}
- terrain:
    preset: pebbles
    overrides: {}
  scoop:
    start_points_m:
    - - 0.4
      - -0.08
    - - 0.4
      - 0.08
    start_jitter_m: 0.01
    surface_z_m: 0.0
    heading_rad: 0.0
    depth_m: 0.07
    drag_length_m: 0.25
    attack_angle_rad: 2.6179938779914944
    closing_angle_rad: 0.0
    lift_height_m: 0.1
    penetrate_speed_m_s: 0.04
    drag_speed_m_s: 0.05
    scoop_duration_s: 1.5
    lift_speed_m_s: 0.05
  primitives:
    swivel_amplitude_rad: 0.0
    swivel_frequency_hz: 0.5
    twist_amplitude_rad: 0.0
    twist_frequency_hz: 0.5
    dive_curve: 0.0
  controller:
    type: raic
    stiffness_linear_n_m: 750.0
    stiffness_rotational_nm_rad: 80.0
    damping_linear_ns_m: 330.0
    damping_rotational_nms_rad: 12.0
    mass_linear_kg: 1.0
    inertia_rotational_kg_m2: 1.0
    f_max_n: 60.0
    t_max_nm: 10.0
    cutoff_force_n: null
    cutoff_torque_nm: null
    scale_force_per_n: null
    scale_torque_per_nm: null
    feedback_cutoff_force_n: null
    feedback_cutoff_torque_nm: null
    feedback_scale_force_per_n: null
    feedback_scale_torque_per_nm: null
  limits:
    force_n: 60.0
    torque_nm: 10.0
  name: raic_pds.pebbles
  description: ''
  method: raic_pds
  trials: null
  grid_point: {}
- terrain:
    preset: pebbles
    overrides: {}
  scoop:
    start_points_m:
    - - 0.4
      - -0.08
    - - 0.4
      - 0.08
    start_jitter_m: 0.01
    surface_z_m: 0.0
    heading_rad: 0.0
    depth_m: 0.07
    drag_length_m: 0.25
    attack_angle_rad: 2.6179938779914944
    closing_angle_rad: 0.0
    lift_height_m: 0.1
    penetrate_speed_m_s: 0.04
    drag_speed_m_s: 0.05
    scoop_duration_s: 1.5
    lift_speed_m_s: 0.05
  primitives:
    swivel_amplitude_rad: 0.5890486225480862
    swivel_frequency_hz: 0.5
    twist_amplitude_rad: 0.2617993877991494
    twist_frequency_hz: 0.5
    dive_curve: 0.66
  controller:
    type: raic
    stiffness_linear_n_m: 750.0
    stiffness_rotational_nm_rad: 80.0
    damping_linear_ns_m: 330.0
    damping_rotational_nms_rad: 12.0
    mass_linear_kg: 1.0
    inertia_rotational_kg_m2: 1.0
    f_max_n: 60.0
    t_max_nm: 10.0
    cutoff_force_n: null
    cutoff_torque_nm: null
    scale_force_per_n: null
    scale_torque_per_nm: null
    feedback_cutoff_force_n: null
    feedback_cutoff_torque_nm: null
    feedback_scale_force_per_n: null
    feedback_scale_torque_per_nm: null
  limits:
    force_n: 60.0
    torque_nm: 10.0
  name: raic_primitives.pebbles
  description: ''
  method: raic_primitives
  trials: null
  grid_point: {}
