# fusionmap reference visual-odometry configuration (`fusionmap vo DATASET --config FILE`).
# Every key is optional (the values below are the defaults); an unknown key is an error.
# The method: ORB features of each frame, matched to the current keyframe's features that have
# depth, pose by PnP RANSAC plus Levenberg-Marquardt refinement (OpenCV), the IMU gyro as a
# rotation prior. docs/visual_odometry.md explains it, and the outputs.
visual_odometry:
  # Features (OpenCV ORB)
  max_features: 1000          # ORB keypoints per frame.
  pyramid_levels: 4           # ORB pyramid levels, scale factor 1.2 between them.
  fast_threshold: 12          # FAST corner threshold (OpenCV's default is 20; lower finds corners on soft textures).

  # Matching
  ratio_test: 0.8             # Lowe's ratio: keep a match when its Hamming distance is below this times the second best.
  max_hamming: 64             # Drop matches with a larger descriptor distance (of 256 bits).
  search_radius_px: 60        # Guided search: a keyframe point is matched only within this radius of its predicted pixel.
  use_gyro_prior: true        # Predict each frame's rotation from the IMU gyro, as the base method (VO + IMU) does.
  max_gyro_disagreement_deg: 2.0  # A pose whose frame-to-frame rotation differs from the gyro's by more is rejected.
  gyro_bias_rest_s: 0.5       # Gyro bias = mean rate over this first stretch of the recording, assumed at rest (0: none).

  # Pose
  min_depth_m: 0.2            # Keyframe points nearer than this have no usable depth.
  max_depth_m: 6.0            # Nor farther: the D435's depth error grows with depth squared.
  ransac_reprojection_px: 2.0 # PnP RANSAC inlier threshold, pixels.
  ransac_iterations: 200      # PnP RANSAC iterations.
  ransac_confidence: 0.999    # PnP RANSAC confidence.
  min_inliers: 20             # Fewer inliers than this is a tracking loss (counted; see reset_when_lost).
  keyframe_inlier_ratio: 0.4  # The frame becomes the new keyframe when its inliers fall below this share of the keyframe's points.
  reset_when_lost: true       # A lost frame with enough features restarts tracking from itself at the predicted pose; false: stay lost until a frame registers with the last keyframe again (RTAB-Map's Odom/ResetCountdown 0).

  # Rate
  max_rate_hz: 0              # Process at most this many frames per second of data; 0 = every frame. 1 = the paper's computer.
