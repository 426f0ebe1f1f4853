name: crossing
description: "Two movers cross the vehicle's line from both sides, timed to meet it mid-route."
bounds: {x: [-10, 45], y: [-20, 20]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 30.0, y: 0.0, yaw: 0.0}
obstacles:
  - {name: from_right, x: 12.0, y: -10.0, radius: 0.7, vx: 0.0, vy: 1.4}
  - {name: from_left, x: 20.0, y: 11.0, radius: 0.7, vx: 0.0, vy: -1.3}
sensing_range: 15.0
time_limit: 40.0
seed: 3
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
