# fusionmap map: the reference configuration. Every key is optional (these are the defaults) and
# an unknown key is an error naming it. RTAB-Map's names are given where the idea is the same.
mapper:
  nodes:
    detection_rate_hz: 0      # Nodes per second at most (Rtabmap/DetectionRate). 0 = auto: the odometry's
                              # own measured rate (10 Hz for fused odometry, 1 Hz for the paper's VO).
                              # `--detection-rate` overrides it.
    linear_update_m: 0.1      # A frame makes a node only after the robot moved this far since the last
                              # node (RGBD/LinearUpdate), m; 0 = not checked.
    angular_update_rad: 0.1   # ... or turned this much (RGBD/AngularUpdate), rad; 0 = not checked. Both 0:
                              # every frame at the detection rate makes a node.
    max_pose_gap_s: 0.2       # A frame with no odometry pose within this (s) makes no node (counted).
    max_heading_std_rad: 0.0  # With the odometry's covariance (--odom-csv): no node while the heading std is
                              # above this, rad; 0 = off. 0.0349 (2 deg) keeps a driven map from its unsettled
                              # start; a scan turning in place learns its heading too slowly and would get no node.
  cloud:
    decimation: 4             # Use every 4th pixel in each image direction (RTAB-Map's cloud export default).
    min_depth_m: 0.2          # Nearer depth is dropped, m.
    max_depth_m: 4.0          # Farther depth is dropped (RTAB-Map's export default 4 m), m.
    voxel_size_m: 0.01        # Voxel filter of the assembled cloud.ply, m; 0 = none.
  grid:
    cell_size_m: 0.05         # Occupancy grid resolution (Grid/CellSize), m.
    max_range_m: 3.0          # Only points nearer the camera than this make the grid (Grid/RangeMax), m:
                              # far floor points, whose depth noise is centimetres, would read as obstacles.
    ground_max_height_m: 0.05 # Points lower than this above the floor are ground: free space, m.
    obstacle_max_height_m: 1.5  # Points between that and this height are obstacles, m; higher ones are ignored.
    hit_log_odds: 0.85        # Log-odds added to the cell an obstacle point falls in.
    miss_log_odds: -0.4       # Log-odds added to each cell a ray crosses, and to a ground point's cell.
    clamp_log_odds: 3.5       # Log-odds are kept within +-this, so the map can change its mind.
  graph:
    stm_seconds: 5.0          # Short-term memory: nodes newer than this (s) are not loop candidates
                              # (RTAB-Map's STM is 10 nodes: 1 s at 10 Hz, 10 s at 1 Hz; seconds mean the same at both).
    proximity_radius_m: 1.0   # Nodes within this of the new one (by odometry) are loop candidates, m; 0 = off.
    proximity_max_angle_rad: 1.0  # ... if they face within this of it, rad.
    max_candidates: 1         # The nearest candidates verified per node (each PnP costs about 11 ms).
    loop_min_score: 0.15      # Appearance loop detection: the best visual-word hypothesis outside STM (TF-IDF
                              # score over shared words, normalised by the node's own, 0..1) is verified by
                              # PnP when its score reaches this; 0 = off.
    min_inliers: 20           # PnP RANSAC inliers a link needs (Vis/MinInliers).
    loop_weights: fixed       # How a verified loop or proximity link is weighted: registration = PnP's
                              # covariance of the camera motion plus the camera calibration's error below,
                              # both carried to the base_link motion; fixed = loop_sigma_m / loop_sigma_rad.
    loop_sigma_m: 0.02        # loop_weights fixed: std of a link's x and y, m.
    loop_sigma_rad: 0.02      # loop_weights fixed: std of its yaw, rad.
    calibration_rotation_std_rad: 0.01    # The camera calibration's error (registration weights): std of the
                                          # mounting's rotation about each axis, rad (0.5 deg extrinsic, and
                                          # 3 px of principal point, which turns the view the same way),
    calibration_translation_std_m: 0.005  # of the mounting's position on each axis, m,
    calibration_scale_std: 0.005          # and of the scale of the measured translation (focal length, depth
                                          # scale), relative. It grows with the motion between the two views.
    odometry_sigma_floor_m: 0.002   # Odometry link std = floor + per_m x distance (and the same in rad),
    odometry_sigma_per_m: 0.02      # when the odometry has no relative-motion covariance (VO, a TUM file
                                    # alone); with fuse's CSV the links take the filter's own.
    odometry_sigma_floor_rad: 0.005
    odometry_sigma_per_rad: 0.1
    max_error_sigmas: 3.0     # A loop link farther than this (in its own stds) after optimising is
                              # rejected and the graph optimised again (RGBD/OptimizeMaxError).
    absolute_priors: true     # With the odometry's covariance: each node's fused pose is an absolute prior
                              # weighted by the filter's covariance (the IPS anchors the map frame).
  memory:                     # RTAB-Map's STM / WM / LTM (needs the database, which is LTM).
    time_threshold_ms: 0.0    # An update slower than this moves nodes from working memory to long-term
                              # memory (Rtabmap/TimeThr), ms; 0 = never for time (the default, as
                              # RTAB-Map's: with a threshold the machine's load decides the map).
    max_working_memory: 1000  # Working memory keeps at most this many nodes beyond STM (Rtabmap/MemoryThr);
                              # 0 = no limit (RTAB-Map's default; a path revisiting everything then keeps
                              # bringing nodes back, and memory and update time grow).
    transfer_batch: 20        # Nodes moved per slow update: those with the fewest loop links, oldest first.
    max_retrieved: 2          # Nodes brought back from LTM per update at most (Rtabmap/MaxRetrieved): the
                              # nearest proximity candidate, and the time neighbours of a loop closure's node.
  database:                   # The map database (map.db: SQLite in WAL mode).
    synchronous: full         # full: every node's commit is flushed to the disk (fsync) before the mapper goes
                              # on, so an OS crash or power loss loses at most the node being written (its cost
                              # per node is measured in docs/mapping.md); normal: the WAL is flushed only at
                              # SQLite's checkpoints, so a power loss can lose the nodes since the last one.
                              # A killed process loses at most the node being written with either.
