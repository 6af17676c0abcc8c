#pragma once
// Trajectory alignment. Each mode maps the estimate onto the ground truth, p_gt ~ s R p_est + t.
//   none    identity                         (evo: no -a/-s flag)
//   origin  first poses made equal           (evo: --align_origin)
//   se3     Umeyama, rotation + translation  (evo: -a;  rpg: se3)
//   sim3    Umeyama with scale               (evo: -as; rpg: sim3)
//   se2     yaw + x,y translation            (planar robots; z untouched)
//   posyaw  yaw + x,y,z translation          (rpg: posyaw, the 4-DOF of visual-inertial odometry)
// With n_align > 0 only the first n_align matched poses are used (evo: --n_to_align; rpg:
// align_num_frames). se3 and sim3 need 3 of them; se2 and posyaw work from 1: with one pose they take
// the yaw between the first orientations and make the first positions equal (rpg's posyaw with
// n_aligned = 1), with 2 or more the yaw that best fits the positions; origin uses the first pose.
#include <Eigen/Geometry>

#include "io/trajectory.hpp"
#include <string>
#include <vector>

namespace fusionmap {

enum class AlignMode { kNone, kOrigin, kSE2, kSE3, kSim3, kPosYaw };

AlignMode parse_align_mode(const std::string& name);
std::string to_string(AlignMode m);

struct Alignment {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
};

/// Least-squares alignment of matched point sets: gt[i] ~ s R est[i] + t (Umeyama 1991).
/// Throws Error for fewer than 3 points, or points too degenerate (collinear or coincident).
Alignment umeyama(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, bool with_scale);

/// Yaw-only rotation plus translation (posyaw), or plus x-y translation only (se2), fitted to the
/// positions (at least 2; rpg's align_umeyama with yaw_only).
Alignment align_yaw(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt, bool translate_z);

/// The same from one pose (rpg's alignPositionYawSingle): the yaw that best turns the estimate's
/// first orientation onto the ground truth's, and the translation that makes the first positions
/// equal (in x-y only when !translate_z).
Alignment align_yaw_first_pose(const Eigen::Vector3d& est_p0, const Eigen::Vector3d& gt_p0,
                               const Eigen::Quaterniond& est_q0, const Eigen::Quaterniond& gt_q0, bool translate_z);

/// `est` (an odometry in its own frame) moved rigidly so that its first pose is the ground
/// truth's pose nearest that stamp: the origin alignment applied to the whole trajectory, so that
/// a map made with it lies in the ground truth's frame. Throws Error when either is empty.
Trajectory started_at_truth(const Trajectory& est, const Trajectory& gt);

/// Alignment by mode. `est_q0`/`gt_q0` are the first matched orientations (for origin).
Alignment align(AlignMode mode, const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt,
                const Eigen::Quaterniond& est_q0, const Eigen::Quaterniond& gt_q0);

}  // namespace fusionmap
