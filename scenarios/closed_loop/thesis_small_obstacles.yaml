name: cl_thesis_small_obstacles
description: "Thesis: small obstacles on and near the straight line, 45/45 deg."
vehicle: {radius: 0.42, offset_d: 0.0, v_max: 3.0, omega_max: 10.0, accel_max: 5.0, alpha_max: 5.0}
bounds: {x: [-50, 50], y: [-50, 50]}
start: {x: 0.0, y: 0.0, yaw: 0.7853981634, v: 0.0, omega: 0.0}
goal: {x: 30.0, y: 30.0, yaw: 0.7853981634}
objective: time_effort
obstacles:
  - {x: 8.0, y: 8.0, radius: 0.5}
  - {x: 15.0, y: 15.6, radius: 0.7}
  - {x: 22.0, y: 21.5, radius: 0.5}
# Closed loop: limited sensing, noisy odometry and obstacle positions, command latency.
sensing_range: 15.0
time_limit: 40.0
seed: 1
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
