name: office
version: 3
description: A 30 m x 16 m office map (rooms, a corridor, 1.5 m doors) and two people; from a room to
  the room across the corridor.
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
- name: walker_corridor
  radius: 0.3
  waypoints:
  - - 0.0
    - 27.0
    - 7.6
  - - 12.0
    - 5.0
    - 7.6
  - - 20.0
    - 27.0
    - 7.6
- name: crosser
  radius: 0.3
  waypoints:
  - - 0.0
    - 18.6
    - 12.0
  - - 4.0
    - 18.6
    - 12.0
  - - 8.0
    - 18.6
    - 4.0
time_limit: 90.0
seed: 4
