# Parameters of every svg_mppi_ros node (docs/parameters.md).
#   ros2 run svg_mppi_ros controller --ros-args --params-file config/svg_mppi.yaml
# world_file: a path, or a name under the package's config/worlds/.
# Descriptions and ranges: ros2 param describe /controller <name>, or nodes/params.py.
# Keys are /**/<node>: they apply in any namespace (namespace:=r1, -r __ns:=/r1).
/**/global_planner:
  ros__parameters:
    world_file: hallway.yaml
    pose_timeout: 0.5  # s
    obstacle_pose_timeout: 10.0  # s: then unknown (kept, believed immovable)
    stamp_source: header  # or receipt (no clock sync with the Vicon PC)
    pose_rate: 50.0  # Hz: the latest pose of every body taken in this often
    plan_on_start: false  # true: plan to the world file's goal; false: wait for goal_pose
    non_movable_mass: 1000.0  # kg
    mass_threshold: 30.0  # kg
    planner: svg
    safety_margin: 0.3  # m
    fallback_margin: 0.26  # m
    waypoint_spacing: 0.5  # m
    count_backing: false
    node_cost_scale: 1.0  # metres of path per kg of Eq. 2 node cost
    midpoint_fallback: true  # no path through Eq. 1 nodes: try gap midpoints
    edge_cost: false  # an edge pays Eq. 2 for boxes it passes deeper than its ends
    rrt_seed: 0
    markers_period: 1.0  # s
    replan_hysteresis: 0.25  # share of the route's cost the mass estimates must change it by
    explore_probability: 0.2  # with mass_estimation: no path? try boxes this likely light; 0 = never
    estimation_prior_sigma: 0.5  # as the monitor's: the prior of a box never pushed
    estimation_prior_outlier: 0.1
/**/controller:
  ros__parameters:
    world_file: hallway.yaml
    pose_timeout: 0.5  # s
    obstacle_pose_timeout: 10.0  # s
    stamp_source: header
    pose_rate: 50.0  # Hz
    non_movable_mass: 1000.0  # kg
    mass_threshold: 30.0  # kg
    goal_tolerance: 0.3  # m
    control_rate: 12.5  # Hz: MPPI (1 / dt)
    command_rate: 12.5  # Hz: cmd_vel (25 for a base with a 0.1 s command timeout)
    command_type: auto  # auto | twist | twist_stamped (Clearpath Jazzy: TwistStamped)
    base_frame: base_link  # frame_id of a TwistStamped
    samples: 32  # K to start from (adapt_samples) or fixed K
    adapt_samples: true  # anytime MPPI: K follows the update times
    update_budget: 0.064  # s: 0.8 x the 80 ms period
    min_samples: 16
    max_samples: 128  # clones built at start
    horizon: 25
    temperature: 0.05
    vx_min: -0.2  # m/s: the velocity limits MPPI commands within
    vx_max: 0.4  # m/s (0.2 for a cautious first run)
    vy_min: -0.2  # m/s
    vy_max: 0.4  # m/s
    wz_min: -0.4  # rad/s
    wz_max: 0.4  # rad/s
    noise_sigma_vx: 0.25  # m/s
    noise_sigma_vy: 0.25  # m/s
    noise_sigma_wz: 0.35  # rad/s
    sampler: halton-spline
    physics_margin: 1000000000.0
    physics_max: 1.0
    physics_iterations: 20  # clone solver iterations (read-only)
    control.weight: 0.05
    waypoint_distance.weight: 1.0
    progress.weight: 3.0
    rotation.weight: 0.3
    contact_force.weight: 1.0
    contact_force.eps: 0.000001  # N over the horizon (Eq. 8's epsilon)
    path_clearance.weight: 1.0
    path_clearance.measure: circle  # or footprint
    movability: continuous
    nominal_mass: 20.0  # kg
    workers: 2
    rollouts_period: 0.5  # s
    rollouts_shown: 16
    diagnostics_period: 1.0  # s
    seed: 0
/**/movability_monitor:
  ros__parameters:
    world_file: hallway.yaml
    pose_timeout: 0.5  # s
    obstacle_pose_timeout: 10.0  # s
    stamp_source: header
    pose_rate: 50.0  # Hz
    odom_timeout: 2.0  # s: no odometry this long -> stalled and slipping are off
    diagnostics_period: 1.0  # s
    non_movable_mass: 1000.0  # kg
    goal_tolerance: 0.3  # m
    mass_threshold: 30.0  # kg (believed at or above: never named)
    epsilon: 0.1  # m/s
    deviation: 0.75
    slip: 0.1  # m/s
    tau_replan: 30.0  # s
    contact_distance: 0.1  # m
    progress_window: 25.0  # s (0 = off)
    progress_radius: 0.5  # m
    progress_name_distance: 0.5  # m
    progress_needs_command: false
    rate: 12.5  # Hz
    retry_period: 1.0  # s
    mass_estimation: true  # beyond the paper: learn box masses from the pushes (false: the paper's monitor)
    estimation_prior_sigma: 0.5  # std of log mass about the world file's
    estimation_prior_outlier: 0.1  # chance the world file is wrong about a box altogether
    estimation_position_noise: 0.005  # m
    estimation_yaw_noise: 0.02  # rad
    estimation_immovable_probability: 0.95
    estimation_stall_time: 2.0  # s: window in which the pushes must favour immovable
    estimation_stall_evidence: 3.0  # log likelihood ratio, immovable : at the threshold
    beliefs_period: 0.5  # s
/**/mock_vicon:
  ros__parameters:
    world_file: hallway.yaml
    occluded: ''  # comma-separated bodies whose poses are withheld (a fault to test with)
    occlude_in_contact: 0.0  # m: withhold a box's pose while the robot is this close; 0 = off
    occluded_as: silence  # or origin: a pose at (0, 0, 0) with a zero quaternion
    rate: 100.0  # Hz
    sim_dt: 0.08  # s
    iterations: 20
    cmd_timeout: 0.5  # s
    publish_clock: false
    reality: twin  # or lab, harsh: a world that is not the model (mujoco for lab, harsh)
    world_engine: ''  # '' = the reality's; pybullet or mujoco
    odom_frame: odom
    base_frame: base_link
