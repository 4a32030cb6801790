# AscTec Firefly hexacopter as modelled in RotorS (firefly.xacro / firefly.yaml).
# SI units; body frame x forward, z up; arm angles counter-clockwise from body x; spin +1 = ccw.
name: firefly
body_mass_kg: 1.5
rotor_mass_kg: 0.005
rotor_count: 6
inertia_kg_m2: [0.0347563, 0.0458929, 0.0977]
arm_length_m: 0.215
arm_angles_rad: [0.5235987755982988, 1.5707963267948966, 2.6179938779693427,
                 -2.6179938779693427, -1.5707963267948966, -0.5235987755982988]
spin: [1, -1, 1, -1, 1, -1]
thrust_coefficient: 8.54858e-6
moment_coefficient: 0.016
max_rotor_speed_rad_s: 838.0
motor_time_constant_up_s: 0.0125
motor_time_constant_down_s: 0.025
rotor_drag_coefficient: 8.06428e-5
collision_radius_m: 0.33
max_tilt_rad: 0.7853981633974483
max_body_rate_rad_s: 3.0
controller_max_tilt_rad: 1.1344640137963142  # 65°: the position controller's tilt clamp
# Forward-looking depth camera (flights without a prior map, `fly --prior-map none`); optional.
depth_camera:
  horizontal_fov_rad: 1.5707963267948966  # 90°
  vertical_fov_rad: 1.0471975511965976    # 60°
  columns: 160
  rows: 120
  min_range_m: 0.3
  max_range_m: 8.0
  rate_hz: 30.0
  noise_per_m2: 0.001        # range noise σ = 0.001·range² m
  dropout_probability: 0.01  # a ray returns nothing
