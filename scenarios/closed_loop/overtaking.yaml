name: overtaking
description: "A slow mover (0.8 m/s) ahead on the same line must be overtaken."
bounds: {x: [-10, 55], y: [-15, 15]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 40.0, y: 0.0, yaw: 0.0}
obstacles:
  - {name: slow_ahead, x: 6.0, y: 0.0, radius: 0.7, vx: 0.8, vy: 0.0}
sensing_range: 15.0
time_limit: 40.0
seed: 4
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
