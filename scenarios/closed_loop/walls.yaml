name: walls
description: >
  Static structure as convex polygons (scenario v3): two walls with a 2.4 m door between them
  across the straight line, and a rotated box before the goal. The planner has polygon slots.
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 24.0, y: 0.0, yaw: 0.0}
bounds: {x: [-5, 30], y: [-15, 15]}
obstacles:
  - {name: wall_left, polygon: [[9.8, 1.2], [10.2, 1.2], [10.2, 12.0], [9.8, 12.0]]}
  - {name: wall_right, polygon: [[9.8, -12.0], [10.2, -12.0], [10.2, -1.2], [9.8, -1.2]]}
  - {name: box, polygon: [[17.0, -0.5], [18.4, 0.9], [17.0, 2.3], [15.6, 0.9]]}
  - {name: walker, radius: 0.4, waypoints: [[0, 14.0, -6.0], [6, 14.0, 0.0], [12, 14.0, 6.0]]}
sensing_range: 15.0
time_limit: 40.0
seed: 3
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.05}
planner: {polygon_slots: 4}
