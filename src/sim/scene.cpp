#include "sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fusionmap {

Scene::Scene(const WorldOptions& w) {
  const Eigen::Vector3d& L = w.room_size_m;
  room_.center = L / 2.0;
  room_.half = L / 2.0;
  room_.uv_offset = L / 2.0;
  for (const Texture& t : w.wall_textures) textures_.emplace_back(t);
  textures_.emplace_back(w.floor_texture);
  textures_.emplace_back(w.ceiling_texture);
  // Faces -x, +x, -y, +y are the walls x = 0, x = max, y = 0, y = max (wall_textures order: x=0, y=0, x=max, y=max).
  room_.face_texture = {0, 2, 1, 3, 4, 5};
  for (const Furniture& f : w.furniture) {
    Box b;
    b.half = f.size_m / 2.0;
    b.center = Eigen::Vector3d(f.center_xy_m.x(), f.center_xy_m.y(), b.half.z());
    b.cos_yaw = std::cos(f.yaw_rad);
    b.sin_yaw = std::sin(f.yaw_rad);
    b.uv_offset = b.half;
    const int tex = static_cast<int>(textures_.size());
    textures_.emplace_back(f.texture);
    b.face_texture.fill(tex);
    furniture_.push_back(b);
  }
  light_in_map_ = Eigen::Vector3d(L.x() / 2.0, L.y() / 2.0, L.z() - 0.1);
}

namespace {
/// The nearest face of a box to q (q in the box's frame, from its centre), seen from inside
/// (`inside`: the room) or from outside (furniture).
NearestSurface nearest_face(const Eigen::Vector3d& q, const Eigen::Vector3d& half, bool inside) {
  const Eigen::Vector3d d = q.cwiseAbs() - half;  // Per axis: < 0 inside the slab.
  int axis = 0;
  NearestSurface n;
  if (inside && d.maxCoeff() <= 0) {
    (-d).minCoeff(&axis);  // The nearest wall from inside.
    n.distance_m = -d[axis];
  } else {
    d.maxCoeff(&axis);  // From outside (or from inside furniture): the face it is beyond the most.
    n.distance_m = d.maxCoeff() <= 0 ? -d.maxCoeff() : d.cwiseMax(0.0).norm();
  }
  n.face = 2 * axis + (q[axis] > 0 ? 1 : 0);
  const Eigen::Vector3d on = q.cwiseMax(-half).cwiseMin(half) + half;  // Clamped onto the box, from its corner.
  const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
  n.uv_m = Eigen::Vector2d(on[u], on[v]);
  return n;
}
}  // namespace

NearestSurface Scene::nearest_surface(const Eigen::Vector3d& p) const {
  NearestSurface best = nearest_face(p - room_.center, room_.half, true);
  for (std::size_t i = 0; i < furniture_.size(); ++i) {
    const Box& b = furniture_[i];
    NearestSurface n = nearest_face(to_box(b, p - b.center), b.half, false);
    if (n.distance_m >= best.distance_m) continue;
    n.face += 6 * static_cast<int>(i + 1);
    best = n;
  }
  return best;
}

Scene::Eye Scene::eye(const Eigen::Vector3d& o) const {
  Eye e;
  e.p_in_map = o;
  e.p_in_box.push_back(o - room_.center);
  for (std::size_t i = 0; i < furniture_.size(); ++i) {
    e.p_in_box.push_back(to_box(furniture_[i], o - furniture_[i].center));
    e.boxes.push_back(static_cast<int>(i));
  }
  return e;
}

Scene::Eye Scene::eye(const Eigen::Vector3d& o, const Frustum& f) const {
  Eye e = eye(o);
  // A box is left out when its corners all lie strictly outside one of the frustum's five
  // half-spaces (z >= 0 and the four side planes through the eye, in the camera frame): a box is
  // convex, and every point of a ray lies inside all five.
  const Eigen::Matrix3d R_camera_map = f.R_map_camera.transpose();
  std::erase_if(e.boxes, [&](int i) {
    const Box& b = furniture_[i];
    std::array<int, 5> outside{};
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner_in_box((c & 1 ? 1 : -1) * b.half.x(), (c & 2 ? 1 : -1) * b.half.y(),
                                          (c & 4 ? 1 : -1) * b.half.z());
      const Eigen::Vector3d p = R_camera_map * (b.center + to_map(b, corner_in_box) - o);
      const double margin = 1e-9 * (1.0 + p.norm());
      outside[0] += p.z() < -margin;
      outside[1] += p.x() - f.x_min * p.z() < -margin;
      outside[2] += f.x_max * p.z() - p.x() < -margin;
      outside[3] += p.y() - f.y_min * p.z() < -margin;
      outside[4] += f.y_max * p.z() - p.y() < -margin;
    }
    return std::find(outside.begin(), outside.end(), 8) != outside.end();
  });
  return e;
}

bool Scene::intersect(const Eye& e, const Eigen::Vector3d& d, SurfaceHit& hit) const {
  FaceHit f;
  if (!hit_room(e.p_in_box[0], d, f)) return false;
  for (int i : e.boxes) hit_box(i, e.p_in_box[i + 1], d, f);
  // The texture coordinates and normal of the nearest face only.
  hit.t = f.t;
  if (f.box < 0) {
    fill_face(room_, e.p_in_box[0] + f.t * d, f.axis, f.positive, true, hit);
  } else {
    const Box& b = furniture_[f.box];
    fill_face(b, e.p_in_box[f.box + 1] + f.t * to_box(b, d), f.axis, f.positive, false, hit);
  }
  return true;
}

void Scene::fill_face(const Box& b, const Eigen::Vector3d& p_local, int axis, bool positive, bool inside,
                      SurfaceHit& hit) {
  const int u_axis = axis == 0 ? 1 : 0;
  const int v_axis = axis == 2 ? 1 : 2;
  hit.uv_m = Eigen::Vector2d(p_local[u_axis] + b.uv_offset[u_axis], p_local[v_axis] + b.uv_offset[v_axis]);
  hit.texture = b.face_texture[2 * axis + (positive ? 1 : 0)];
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis] = (positive != inside) ? 1.0 : -1.0;  // Outward on a box, inward in the room.
  hit.n_in_map = to_map(b, n_local);
}

bool Scene::hit_room(const Eigen::Vector3d& p, const Eigen::Vector3d& d, FaceHit& hit) const {
  double t_exit = std::numeric_limits<double>::infinity();
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(p[i]) > room_.half[i]) return false;
    if (d[i] == 0.0) continue;
    const double t = ((d[i] > 0 ? room_.half[i] : -room_.half[i]) - p[i]) / d[i];
    if (t < t_exit) {
      t_exit = t;
      axis = i;
    }
  }
  if (axis < 0) return false;
  hit = {t_exit, -1, axis, d[axis] > 0};
  return true;
}

bool Scene::hit_box(int index, const Eigen::Vector3d& p, const Eigen::Vector3d& d, FaceHit& hit) const {
  const Box& b = furniture_[index];
  const Eigen::Vector3d q = to_box(b, d);
  double t_near = 0.0, t_far = hit.t;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (q[i] == 0.0) {
      if (std::abs(p[i]) > b.half[i]) return false;
      continue;
    }
    const double inv = 1.0 / q[i];
    double t0 = (-b.half[i] - p[i]) * inv;
    double t1 = (b.half[i] - p[i]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) {
      t_near = t0;
      axis = i;
    }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return false;
  }
  if (axis < 0) return false;  // The origin is inside the box, or it is beyond hit.t.
  hit = {t_near, index, axis, q[axis] < 0};
  return true;
}

}  // namespace fusionmap
