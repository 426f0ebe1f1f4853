name: cl_thesis_free_45_45
description: "Thesis: obstacle-free, yaw 45 deg at both ends. Analytic minimum time 14.742 s (objective time)."
vehicle: {radius: 0.42, offset_d: 0.0, v_max: 3.0, omega_max: 10.0, accel_max: 5.0, alpha_max: 5.0}
bounds: {x: [-50, 50], y: [-50, 50]}
start: {x: 0.0, y: 0.0, yaw: 0.7853981634, v: 0.0, omega: 0.0}
goal: {x: 30.0, y: 30.0, yaw: 0.7853981634}
objective: time
obstacles: []
# Closed loop: limited sensing, noisy odometry and obstacle positions, command latency.
sensing_range: 15.0
time_limit: 40.0
seed: 1
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
