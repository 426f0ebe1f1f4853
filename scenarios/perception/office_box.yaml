name: office_box
version: 3
description: 'The office with a box on the floor in the corridor that is not in the map: only the scan
  sees it (1.4 m left beside it).'
bounds:
  x:
  - 0.5
  - 29.5
  y:
  - 0.5
  - 15.5
vehicle:
  radius: 0.25
  v_max: 2.0
  omega_max: 3.0
  accel_max: 3.0
  alpha_max: 6.0
start:
  x: 2.0
  y: 3.0
  yaw: 1.57
goal:
  x: 26.5
  y: 13.0
  yaw: 0.0
map: maps/office.yaml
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
obstacles:
- name: box
  polygon:
  - - 13.0
    - 7.2
  - - 13.8
    - 7.2
  - - 13.8
    - 7.6
  - - 13.0
    - 7.6
time_limit: 90.0
seed: 4
