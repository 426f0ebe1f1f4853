# Parameters of ugv_ps_planner's planner_node (every declared parameter, with its default).
# Load with: ros2 run ugv_ps_planner planner_node --ros-args --params-file <share>/config/planner.yaml
# Read-only parameters (vehicle.*, bounds.*, control_rate, cmd_vel_stamped, base_frame) take effect
# at start-up; the others can also be changed at runtime (invalid values are rejected).
/**:
  ros__parameters:
    # --- node
    planning_frame: ""  # Frame of odometry, goals and obstacles; empty: the first odometry message's frame.
    control_rate: 20.0  # Rate of ``cmd_vel`` and of the planning loop, Hz.
    odom_timeout: 0.5  # Odometry older than this stops the vehicle, s.
    cmd_vel_stamped: false  # Publish geometry_msgs/TwistStamped instead of Twist.
    base_frame: "base_link"  # frame_id of TwistStamped commands.
    plan_points: 60  # Poses in each published Path.
    diagnostics_period: 1.0  # Period of /diagnostics, s.
    prediction_display: 3.0  # How far ahead ~/predicted_obstacles shows each obstacle's predicted...
    warn_period: 2.0  # Shortest interval between two warnings of the same kind, s.
    # --- receding-horizon planner
    nodes: 20  # Polynomial degree N of each solve.
    slots: 8  # Obstacle slots of the NLP (the most relevant tracks fill them).
    check_points: 1  # Clearance check points per node interval (None: the optimiser's def...
    objective: "time_effort"  # ``time``, ``time_effort`` or ``time_effort_clearance``.
    w_effort: 1.0  # Objective weights.
    w_clearance: 1.0  # Objective weights.
    margin: 0.15  # Clearance the plans keep from the predicted circles.
    replan_period: 0.2  # Period of the periodic replans.
    solve_budget: 0.1  # Wall-time cap of one solve, and the look-ahead of the latency compe...
    horizon: 8.0  # Length of the bounded horizon used when the goal is far.
    max_free_time: 20.0  # Largest estimated time-to-go for which the goal is planned with a f...
    w_terminal: 2.0  # Weight of the time-to-go cost in bounded-horizon mode.
    goal_tolerance: 0.3  # Goal-reached tolerances.
    yaw_tolerance: 0.35  # Goal-reached tolerances.
    deviation_threshold: 0.6  # Position error from the plan that triggers a replan.
    final_approach: 0.8  # Remaining plan time below which periodic replans stop (the plan is ...
    k_along: 1.0  # Along-track feedback gain, 1/s.
    track_gain: 1.0  # Cross-track feedback: the lateral error behaves as a second-order s...
    track_bandwidth: 1.5  # Cross-track feedback: the lateral error behaves as a second-order s...
    track_damping: 0.8  # Cross-track feedback: the lateral error behaves as a second-order s...
    command_latency: 0.0  # Known delay between a command and its effect, added to the look-ahead.
    sensing_range: .inf  # Observations whose circle is farther than this are ignored.
    route_resolution: 0.5  # Cell size of the route grid.
    control_authority: 0.9  # Fraction of the base's acceleration limits the plans may use (0 < f...
    limits_between_nodes: true  # Enforce the acceleration limits at the check points too (see :class...
    verify_integration: false  # Also re-integrate each plan (adds a few ms per solve).
    # --- obstacle tracker
    tracker.position_noise: 0.05  # Standard deviation of an observed centre, m.
    tracker.accel_noise: 0.1  # Standard deviation of the white acceleration that drives the veloci...
    tracker.initial_speed_std: 3.0  # Velocity standard deviation of a new track, m/s.
    tracker.timeout: 1.0  # A track not observed for this long is dropped, s.
    tracker.inflation_sigma: 2.0  # Predicted radii grow at ``inflation_sigma`` times the velocity stan...
    tracker.max_growth: 0.5  # Cap on that growth rate, m/s.
    tracker.max_inflation: 1.0  # Cap on the inflation itself, m (the growth saturates there).
    tracker.static_speed: 0.1  # A track whose estimated speed stays below this is treated as static...
    tracker.static_age: 1.0  # Age a track needs before it can be classified static, s.
    # --- vehicle (read-only)
    vehicle.radius: 0.42  # Radius of the circle that covers the vehicle, in m (seed: 0.42).
    vehicle.offset_d: 0.0  # Distance of the reference point ahead of the axle midpoint, in m (d...
    vehicle.v_max: 3.0  # Speed limit, m/s. Reverse is limited to ``v_min``.
    vehicle.omega_max: 10.0  # Yaw-rate limit, rad/s.
    vehicle.accel_max: 5.0  # Limit on ``|dv/dt|``, m/s^2.
    vehicle.alpha_max: 5.0  # Limit on ``|domega/dt|``, rad/s^2.
    vehicle.v_min: -3.0  # Lowest (most negative) speed; defaults to ``-v_max`` as in the seed.
    vehicle.a_lat: 0.0  # Lateral-acceleration limit ``|v omega| <= a_lat`` (Choi); ``None`` ...
    # --- workspace bounds of the reference point (read-only)
    bounds.x_min: -50.0  # x_min
    bounds.x_max: 50.0  # x_max
    bounds.y_min: -50.0  # y_min
    bounds.y_max: 50.0  # y_max
