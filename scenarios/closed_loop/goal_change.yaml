name: goal_change
description: "Heading for (30, 30), the goal moves at t = 5 s to (0, 30), facing west; a static obstacle sits between."
bounds: {x: [-10, 40], y: [-10, 40]}
start: {x: 0.0, y: 0.0, yaw: 0.7853981634}
goal: {x: 30.0, y: 30.0, yaw: 0.7853981634}
obstacles:
  - {name: block, x: 9.0, y: 20.0, radius: 2.5}
goal_changes:
  - {t: 5.0, x: 0.0, y: 30.0, yaw: 3.1415926536}
sensing_range: 15.0
time_limit: 40.0
seed: 6
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
