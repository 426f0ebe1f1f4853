name: corridor_scan
description: A 14 m corridor between two rows of posts; 1.3 m clear width for a 0.84 m vehicle (0.23 m
  each side).
bounds:
  x:
  - -5
  - 40
  y:
  - -12
  - 12
start:
  x: 0.0
  y: 0.0
  yaw: 0.0
goal:
  x: 32.0
  y: 0.0
  yaw: 0.0
obstacles:
- x: 8.0
  y: 1.15
  radius: 0.5
- x: 8.0
  y: -1.15
  radius: 0.5
- x: 9.0
  y: 1.15
  radius: 0.5
- x: 9.0
  y: -1.15
  radius: 0.5
- x: 10.0
  y: 1.15
  radius: 0.5
- x: 10.0
  y: -1.15
  radius: 0.5
- x: 11.0
  y: 1.15
  radius: 0.5
- x: 11.0
  y: -1.15
  radius: 0.5
- x: 12.0
  y: 1.15
  radius: 0.5
- x: 12.0
  y: -1.15
  radius: 0.5
- x: 13.0
  y: 1.15
  radius: 0.5
- x: 13.0
  y: -1.15
  radius: 0.5
- x: 14.0
  y: 1.15
  radius: 0.5
- x: 14.0
  y: -1.15
  radius: 0.5
- x: 15.0
  y: 1.15
  radius: 0.5
- x: 15.0
  y: -1.15
  radius: 0.5
- x: 16.0
  y: 1.15
  radius: 0.5
- x: 16.0
  y: -1.15
  radius: 0.5
- x: 17.0
  y: 1.15
  radius: 0.5
- x: 17.0
  y: -1.15
  radius: 0.5
- x: 18.0
  y: 1.15
  radius: 0.5
- x: 18.0
  y: -1.15
  radius: 0.5
- x: 19.0
  y: 1.15
  radius: 0.5
- x: 19.0
  y: -1.15
  radius: 0.5
- x: 20.0
  y: 1.15
  radius: 0.5
- x: 20.0
  y: -1.15
  radius: 0.5
- x: 21.0
  y: 1.15
  radius: 0.5
- x: 21.0
  y: -1.15
  radius: 0.5
- x: 22.0
  y: 1.15
  radius: 0.5
- x: 22.0
  y: -1.15
  radius: 0.5
- x: 8.0
  y: 2.1
  radius: 0.5
- x: 8.0
  y: -2.1
  radius: 0.5
- x: 8.0
  y: 3.1
  radius: 0.5
- x: 8.0
  y: -3.1
  radius: 0.5
- x: 8.0
  y: 4.1
  radius: 0.5
- x: 8.0
  y: -4.1
  radius: 0.5
- x: 8.0
  y: 5.1
  radius: 0.5
- x: 8.0
  y: -5.1
  radius: 0.5
- x: 8.0
  y: 6.1
  radius: 0.5
- x: 8.0
  y: -6.1
  radius: 0.5
- x: 8.0
  y: 7.1
  radius: 0.5
- x: 8.0
  y: -7.1
  radius: 0.5
- x: 8.0
  y: 8.1
  radius: 0.5
- x: 8.0
  y: -8.1
  radius: 0.5
time_limit: 40.0
seed: 7
latency: 0.03
planner:
  margin: 0.1
  slots: 12
perception: scan
scan:
  beams: 720
  fov: 4.71
  range_max: 10.0
  range_noise: 0.01
  rate: 10.0
  mount:
  - 0.1
  - 0.0
  - 0.0
version: 3
