name: late_obstacle
description: "An obstacle appears at t = 3 s on the route, 8-9 m ahead of the vehicle, already inside the sensing range; a mover crosses later."
bounds: {x: [-10, 45], y: [-15, 15]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 30.0, y: 0.0, yaw: 0.0}
obstacles:
  - {name: popup, x: 13.0, y: 0.2, radius: 1.0, appear_at: 3.0}
  - {name: walker, radius: 0.5, waypoints: [[0, 22, -8], [8, 22, 0], [14, 22, 8]]}
sensing_range: 15.0
time_limit: 40.0
seed: 5
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
