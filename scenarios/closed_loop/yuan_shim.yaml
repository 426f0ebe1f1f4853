name: yuan_shim
description: "Yuan & Shim (2013) Sec. 5: (0,0) -> (100,100), heading pi/3 at both ends, vehicle radius 2, two radius-8 movers, sensing range 30 (tf about 15 s in the paper). The paper's speed limits are not printed; 12 m/s and 4 m/s^2 reproduce its tf."
vehicle: {radius: 2.0, offset_d: 0.0, v_max: 12.0, omega_max: 1.5, accel_max: 4.0, alpha_max: 2.0}
bounds: {x: [-20, 130], y: [-20, 130]}
start: {x: 0.0, y: 0.0, yaw: 1.0471975512, v: 0.0, omega: 0.0}
goal: {x: 100.0, y: 100.0, yaw: 1.0471975512}
objective: time_effort
obstacles:
  - {name: obstacle1, x: 10.0, y: 70.0, radius: 8.0, vx: 5.0, vy: -3.0}
  - {name: obstacle2, x: 50.0, y: 90.0, radius: 8.0, vx: 4.0, vy: -3.0}
sensing_range: 30.0
time_limit: 40.0
seed: 1
latency: 0.03
noise: {odom_pos: 0.02, odom_yaw: 0.005, obstacle_pos: 0.1}
planner: {margin: 0.3}
