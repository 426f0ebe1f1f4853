name: clutter
description: "34 static posts (radius 0.4-1.2 m, gaps >= 1.3 m) between start and goal; sensing 12 m."
bounds: {x: [-5, 45], y: [-20, 20]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 38.0, y: 0.0, yaw: 0.0}
obstacles:
  - {x: 9.37, y: 3.92, radius: 0.77}
  - {x: 15.12, y: -4.06, radius: 1.03}
  - {x: 31.15, y: -9.03, radius: 0.92}
  - {x: 12.95, y: 13.07, radius: 1.14}
  - {x: 23.08, y: 7.08, radius: 0.81}
  - {x: 28.78, y: -1.45, radius: 0.67}
  - {x: 12.34, y: -7.66, radius: 0.82}
  - {x: 16.93, y: 4.57, radius: 0.41}
  - {x: 21.85, y: -1.81, radius: 0.64}
  - {x: 10.28, y: 10.49, radius: 1.04}
  - {x: 13.58, y: 5.49, radius: 0.65}
  - {x: 18.79, y: 2.24, radius: 0.55}
  - {x: 25.94, y: 1.36, radius: 0.9}
  - {x: 16.49, y: -13.95, radius: 1.04}
  - {x: 19.58, y: -4.86, radius: 0.8}
  - {x: 6.8, y: 11.33, radius: 1.19}
  - {x: 5.76, y: -3.97, radius: 0.98}
  - {x: 13.43, y: 1.88, radius: 0.73}
  - {x: 27.23, y: 12.84, radius: 1.11}
  - {x: 22.63, y: -9.51, radius: 1.16}
  - {x: 4.39, y: 2.92, radius: 0.79}
  - {x: 22.04, y: 1.79, radius: 1.11}
  - {x: 20.38, y: 11.68, radius: 0.59}
  - {x: 22.85, y: -5.0, radius: 0.92}
  - {x: 12.4, y: -13.08, radius: 0.47}
  - {x: 23.79, y: 10.67, radius: 0.68}
  - {x: 15.03, y: -11.17, radius: 0.61}
  - {x: 31.43, y: -5.07, radius: 0.87}
  - {x: 7.61, y: -0.96, radius: 0.57}
  - {x: 26.18, y: -11.77, radius: 0.93}
  - {x: 27.15, y: 7.57, radius: 0.46}
  - {x: 18.55, y: -10.13, radius: 0.42}
  - {x: 26.2, y: -4.07, radius: 1.15}
  - {x: 33.28, y: 1.64, radius: 1.19}
sensing_range: 12.0
time_limit: 50.0
seed: 8
latency: 0.03
noise: {odom_pos: 0.01, odom_yaw: 0.005, obstacle_pos: 0.03}
