# fusionmap_mapper_node's private parameters (load into the node's namespace; see
# launch/paper_robot_mapping.launch and docs/mapping.md, "The mapper node"). Every key is here with
# its default; an unknown key is an error that names it.
rgb_topic: camera/color/image_raw                       # sensor_msgs/Image: rgb8, bgr8, rgba8, bgra8 or mono8.
depth_topic: camera/aligned_depth_to_color/image_raw    # sensor_msgs/Image aligned to the colour camera: 16UC1 (mm) or 32FC1 (m).
camera_info_topic: camera/color/camera_info             # The colour camera's intrinsics (the first message; a pinhole).
odom_topic: odometry/filtered_map                       # nav_msgs/Odometry the nodes take their poses from: fusionmap_node's
                                                        # global estimate (map frame, with the IPS); its pose covariance gives
                                                        # each node's prior. A local odometry (odom frame) works too.
calibration: calibration.yaml   # The robot's calibration.yaml: the camera's mounting T_base_camera (required).
mapper_config: ""               # config/mapper.yaml form (detection rate, thresholds, links, memory); "" = the defaults.
                                # nodes.detection_rate_hz 0 follows the odometry's measured rate (the paper's 10 Hz).
database: map.db                # Written as it goes, each node committed when made; an existing map is continued. "" = none.
map_frame: map
odom_frame: odom                # map -> odom = the graph's pose of its newest node times the inverse of odom -> base_link
base_link_frame: base_link      # at that node's stamp, from /tf (the localization node's), so odom stays continuous (REP-105).
publish_tf: true                # Send map -> odom (set fusionmap_node's publish_map_tf to false: one publisher per frame).
map_update_rate: 1.0            # /map (nav_msgs/OccupancyGrid), mapper/cloud (PointCloud2, when subscribed) and mapper/path, Hz.
tf_rate: 20.0                   # map -> odom is sent again at this rate, stamped now, Hz.
sync_tolerance: 0.005           # Colour and depth pair when their stamps are this near, s.
odometry_wait: 0.5              # A frame waits for odometry at or after its stamp this long (in later frames' stamps), s.
max_held_frames: 30             # Frames held at most while they wait; older ones are dropped and counted.
queue_size: 10                  # Subscriber queue of the image topics.
localization: false             # true: localize against the map in `database` (it must exist and is not written): no node is
                                # made; at the detection rate a frame is registered to the map as a loop closure would be
                                # (by its visual words anywhere, or near the odometry carried by the last correction), and
                                # map -> odom follows each registration.
