name: cl_thesis_moving_case1
description: "Thesis dynamic case 1: obstacle from (5, 5) at 1.5 m/s heading pi/4 (radius 1 m assumed)."
vehicle: {radius: 0.42, offset_d: 0.0, v_max: 3.0, omega_max: 10.0, accel_max: 5.0, alpha_max: 5.0}
bounds: {x: [-50, 50], y: [-50, 50]}
start: {x: 0.0, y: 0.0, yaw: 0.7853981634, v: 0.0, omega: 0.0}
goal: {x: 30.0, y: 30.0, yaw: 0.7853981634}
objective: time
obstacles:
  - {x: 5.0, y: 5.0, radius: 1.0, vx: 1.0606601718, vy: 1.0606601718}
# Closed loop: limited sensing, noisy odometry and obstacle positions, command latency.
sensing_range: 15.0
time_limit: 40.0
seed: 1
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
