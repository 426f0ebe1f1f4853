name: head_on
description: "A mover comes straight down the vehicle's line at 1.5 m/s; seen at 15 m."
bounds: {x: [-10, 45], y: [-15, 15]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 30.0, y: 0.0, yaw: 0.0}
obstacles:
  - {name: oncoming, x: 32.0, y: 0.0, radius: 0.6, vx: -1.5, vy: 0.0}
sensing_range: 15.0
time_limit: 40.0
seed: 2
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
