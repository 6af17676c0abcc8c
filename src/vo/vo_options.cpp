#include "vo/vo_options.hpp"

#include "core/yaml_reader.hpp"

namespace fusionmap {

void VoOptions::validate(const std::string& where) const {
  auto key = [](const char* k) { return std::string("visual_odometry.") + k; };
  if (max_features < 10) throw ConfigError(where, key("max_features"), "must be >= 10");
  if (pyramid_levels < 1 || pyramid_levels > 12) throw ConfigError(where, key("pyramid_levels"), "must be in [1, 12]");
  if (fast_threshold < 1 || fast_threshold > 100) throw ConfigError(where, key("fast_threshold"), "must be in [1, 100]");
  if (!(ratio_test > 0 && ratio_test <= 1)) throw ConfigError(where, key("ratio_test"), "must be in (0, 1]");
  if (max_hamming < 1 || max_hamming > 256) throw ConfigError(where, key("max_hamming"), "must be in [1, 256]");
  if (!(search_radius_px > 0)) throw ConfigError(where, key("search_radius_px"), "must be > 0");
  if (!(max_gyro_disagreement_deg > 0)) throw ConfigError(where, key("max_gyro_disagreement_deg"), "must be > 0");
  if (!(gyro_bias_rest_s >= 0)) throw ConfigError(where, key("gyro_bias_rest_s"), "must be >= 0");
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) {
    throw ConfigError(where, key("max_depth_m"), "needs 0 < min_depth_m < max_depth_m");
  }
  if (!(ransac_reprojection_px > 0)) throw ConfigError(where, key("ransac_reprojection_px"), "must be > 0");
  if (ransac_iterations < 1) throw ConfigError(where, key("ransac_iterations"), "must be >= 1");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) throw ConfigError(where, key("ransac_confidence"), "must be in (0, 1)");
  if (min_inliers < 6) throw ConfigError(where, key("min_inliers"), "must be >= 6 (a pose has 6 unknowns)");
  if (!(keyframe_inlier_ratio >= 0 && keyframe_inlier_ratio <= 1)) {
    throw ConfigError(where, key("keyframe_inlier_ratio"), "must be in [0, 1]");
  }
  if (!(max_rate_hz >= 0)) throw ConfigError(where, key("max_rate_hz"), "must be >= 0");
}

VoOptions load_vo_options(const std::string& path) {
  YamlReader root = YamlReader::from_file(path);
  YamlReader r = root.child("visual_odometry");
  VoOptions o;
  r.read("max_features", o.max_features);
  r.read("pyramid_levels", o.pyramid_levels);
  r.read("fast_threshold", o.fast_threshold);
  r.read("ratio_test", o.ratio_test);
  r.read("max_hamming", o.max_hamming);
  r.read("search_radius_px", o.search_radius_px);
  r.read("use_gyro_prior", o.use_gyro_prior);
  r.read("max_gyro_disagreement_deg", o.max_gyro_disagreement_deg);
  r.read("gyro_bias_rest_s", o.gyro_bias_rest_s);
  r.read("min_depth_m", o.min_depth_m);
  r.read("max_depth_m", o.max_depth_m);
  r.read("ransac_reprojection_px", o.ransac_reprojection_px);
  r.read("ransac_iterations", o.ransac_iterations);
  r.read("ransac_confidence", o.ransac_confidence);
  r.read("min_inliers", o.min_inliers);
  r.read("keyframe_inlier_ratio", o.keyframe_inlier_ratio);
  r.read("reset_when_lost", o.reset_when_lost);
  r.read("max_rate_hz", o.max_rate_hz);
  r.finish();
  root.finish();
  o.validate(path);
  return o;
}

}  // namespace fusionmap
