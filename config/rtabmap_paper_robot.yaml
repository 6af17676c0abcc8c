# rtabmap_ros parameters for fusionmap's fused odometry (written by fusionmap rtabmap-params).
# Odometry rate 10 Hz, from frequency in config/paper_robot.yaml.
# Load into the rtabmap node: <rosparam command="load" file="this file"/>, and remap its odom topic to
# /odometry/filtered (docs/rtabmap.md).
frame_id: base_link
# Empty: rtabmap takes the odometry from the odom topic, not from TF, and weights each link by the
# message's twist covariance. Set it to the odom frame (odom) to use TF instead: the
# links then get odom_tf_linear_variance and odom_tf_angular_variance, not the filter's covariance.
odom_frame_id: ""
subscribe_depth: true
approx_sync: true
# The paper's proposed method: detection (and map update) synchronised to the fused rate.
Rtabmap/DetectionRate: "10"
# Short-term memory in nodes: 5 s (graph.stm_seconds) at 10 Hz. RTAB-Map's default, 10 nodes at
# 1 Hz, would hold only 1 s of a 10 Hz run.
Mem/STMSize: "50"
# A node only after this much motion (our mapper's nodes.linear_update_m / angular_update_rad).
RGBD/LinearUpdate: "0.1"
RGBD/AngularUpdate: "0.1"
