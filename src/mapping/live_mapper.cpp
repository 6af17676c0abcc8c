#include "mapping/live_mapper.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "mapping/loop_closure.hpp"

namespace fusionmap::mapping {

LiveMapper::LiveMapper(const CameraIntrinsics& K, const Calibration& calib, const MapperOptions& opt, MapDatabase* db,
                       LiveMapperOptions live)
    : K_(K), calib_(calib), opt_(opt), db_(db), live_(live) {}

void LiveMapper::add_odometry(double t, const Eigen::Isometry3d& T_world_base, const Eigen::Matrix3d* covariance) {
  const StampedPose p = StampedPose::at(t, T_world_base);
  if (odom_) {
    odom_->append(p, covariance);
    return;
  }
  if (!first_poses_.empty() && !(t > first_poses_.back().t)) {
    throw Error(fmt::format("odometry: a pose at t = {:.6f} s after one at {:.6f} s: the odometry must go forward in time",
                            t, first_poses_.back().t));
  }
  first_poses_.push_back(p);
  if (covariance) {
    StampedCovariance c;
    c.t = t;
    c.cov = *covariance;
    first_covariances_.push_back(c);
  }
  if (first_poses_.size() < 2) return;
  odom_ = std::make_unique<OdometrySource>(std::move(first_poses_), "odometry");
  if (!first_covariances_.empty()) odom_->set_covariances(std::move(first_covariances_));
}

void LiveMapper::add_frame(RgbdFrame frame) {
  held_.push_back(std::move(frame));
  while (static_cast<int>(held_.size()) > live_.max_held_frames) {
    held_.pop_front();
    ++dropped_;
  }
}

bool LiveMapper::start(bool with_what_there_is) {
  if (mapper_) return true;
  const bool is_auto = opt_.nodes.detection_rate_hz <= 0;
  const int needed = with_what_there_is ? 2 : live_.rate_poses;
  if (is_auto && (!odom_ || static_cast<int>(odom_->poses().size()) < needed)) return false;
  rate_hz_ = is_auto ? odom_->measured_rate_hz() : opt_.nodes.detection_rate_hz;
  mapper_ = std::make_unique<Mapper>(K_, calib_, rate_hz_, opt_, db_, live_.localization);
  mapper_->run().rate_is_auto = is_auto;
  links_seen_ = mapper_->run().links.size();
  return true;
}

bool LiveMapper::ready_for(const RgbdFrame& f) const {
  if (odom_ && odom_->poses().back().t >= f.t) return true;
  return !held_.empty() && held_.back().t - f.t > live_.odometry_wait_s;
}

int LiveMapper::closures_since(std::size_t first_link) const {
  int n = 0;
  const std::vector<Link>& links = mapper_->run().links;
  for (std::size_t k = first_link; k < links.size(); ++k) n += links[k].type != LinkType::kOdometry;
  return n;
}

LiveMapper::Update LiveMapper::update() {
  Update u;
  while (!held_.empty() && ready_for(held_.front())) {
    if (!start()) break;
    RgbdFrame f = std::move(held_.front());
    held_.pop_front();
    ++mapper_->run().frames;
    if (live_.localization) {
      u.relocalized = localize(std::move(f)) || u.relocalized;
      continue;
    }
    const double t = f.t;
    const bool made = odom_ && offer_frame(*mapper_, *odom_, t, [&](RgbdFrame& out) {
      if (f.rgb.cols != K_.width || f.rgb.rows != K_.height || f.rgb.size() != f.depth.size()) {
        return fmt::format("frame at t = {:.3f} s: {}x{} colour, {}x{} depth, but the camera is {}x{}", t, f.rgb.cols,
                           f.rgb.rows, f.depth.cols, f.depth.rows, K_.width, K_.height);
      }
      out = std::move(f);
      return std::string();
    });
    if (!odom_) {
      MapRun& run = mapper_->run();
      if (run.no_pose++ == 0) run.first_no_pose_t = t;
    }
    u.nodes += made;
  }
  if (!mapper_ || live_.localization) return u;
  u.closures = closures_since(links_seen_);
  links_seen_ = mapper_->run().links.size();
  if (u.closures > 0) {
    mapper_->optimise();
    u.optimised = true;
  }
  return u;
}

void LiveMapper::finish() {
  if (!start(true)) return;  // No odometry at all: nothing can be mapped.
  live_.odometry_wait_s = -1.0;  // Every held frame is ready.
  update();
  if (!live_.localization) mapper_->optimise();
}

bool LiveMapper::agrees(const Eigen::Isometry3d& c, const Registration& now, const Registration& r) const {
  const Eigen::Isometry3d there = c * now.T_world_base;
  const Eigen::AngleAxisd turn(there.linear().transpose() * now.T_map_base.linear());
  const double travelled = (now.T_world_base.translation() - r.T_world_base.translation()).head<2>().norm();
  return (there.translation() - now.T_map_base.translation()).head<2>().norm() <=
             live_.confirm_distance_m + live_.confirm_drift * travelled &&
         std::abs(turn.angle()) <= live_.confirm_angle_rad;
}

bool LiveMapper::localize(RgbdFrame f) {
  if (f.t - last_try_t_ < 1.0 / rate_hz_ - 1e-9) return false;  // The detection rate.
  const std::optional<Eigen::Isometry3d> T_world_base =
      odom_ ? odom_->pose_at(f.t, opt_.nodes.max_pose_gap_s) : std::nullopt;
  if (!T_world_base) return false;
  last_try_t_ = f.t;
  ++tries_;
  const Relocalization r = mapper_->localize(f, Eigen::Isometry3d(correction_ * *T_world_base));
  if (!r.ok) return false;
  const double sd_xy = std::sqrt(std::max(r.covariance(0, 0), r.covariance(1, 1)));
  if (sd_xy > live_.max_registration_std_m || std::sqrt(r.covariance(2, 2)) > live_.max_registration_std_rad) {
    ++ill_posed_;
    return false;
  }
  const Eigen::Isometry3d correction = r.T_map_base * T_world_base->inverse();
  const Registration now{f.t, r.T_map_base, *T_world_base};
  while (!recent_.empty() && f.t - recent_.front().t > live_.confirm_window_s) recent_.pop_front();
  const long partners = std::count_if(recent_.begin(), recent_.end(), [&](const Registration& k) {
    return agrees(k.T_map_base * k.T_world_base.inverse(), now, k);
  });
  recent_.push_back(now);
  const bool with_current =
      located_ && agrees(correction_, now, Registration{located_->t, located_->T_map_base, located_->T_world_base});
  const bool confirmed = located_ ? with_current || partners >= live_.confirm_jump : partners >= 1;
  if (!confirmed) {
    ++unconfirmed_;
    return false;
  }
  ++relocalized_;
  correction_ = correction;
  located_ = Anchor{f.t, r.T_map_base, *T_world_base};
  return true;
}

void LiveMapper::optimise() {
  if (mapper_ && !mapper_->run().nodes.empty()) mapper_->optimise();
}

std::optional<LiveMapper::Anchor> LiveMapper::anchor() const {
  if (live_.localization) return located_;
  if (!mapper_ || mapper_->run().nodes.empty()) return std::nullopt;
  const MapRun& run = mapper_->run();
  Anchor a;
  const std::size_t last = run.nodes.size() - 1;
  a.t = run.nodes[last].t;
  a.T_world_base = run.nodes[last].T_map_base;
  a.T_map_base = poses().back();
  return a;
}

std::vector<Eigen::Isometry3d> LiveMapper::poses() const {
  std::vector<Eigen::Isometry3d> out;
  if (!mapper_) return out;
  const MapRun& run = mapper_->run();
  const std::size_t optimised = run.graph.poses.size();
  // The correction of the newest optimised node carries the nodes made since.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  if (optimised > 0) correction = run.optimized_pose(optimised - 1) * run.nodes[optimised - 1].T_map_base.inverse();
  for (std::size_t i = 0; i < run.nodes.size(); ++i) {
    out.push_back(i < optimised ? run.optimized_pose(i) : Eigen::Isometry3d(correction * run.nodes[i].T_map_base));
  }
  return out;
}

GlobalGrid LiveMapper::grid() const {
  std::vector<LocalGrid> locals;
  if (mapper_) {
    for (const MapNode& n : mapper_->run().nodes) locals.push_back(n.grid);
  }
  return assemble_grid(locals, poses(), opt_.grid);
}

Cloud LiveMapper::cloud() const {
  if (!mapper_) return {};
  if (db_) return assemble_cloud(mapper_->run().nodes, poses(), opt_.cloud, *db_, K_, calib_.T_base_camera);
  return assemble_cloud(mapper_->run().nodes, poses(), opt_.cloud);
}

const MapRun& LiveMapper::run() const {
  if (!mapper_) throw Error("the live mapper has not started: no odometry rate yet");
  return mapper_->run();
}

}  // namespace fusionmap::mapping
