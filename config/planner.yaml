# Placeholder until the ROS 2 node lands: planner parameters will be declared from here.
ugv_ps_planner:
  ros__parameters: {}
