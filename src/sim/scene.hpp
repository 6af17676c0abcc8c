#pragma once
// The room as the camera sees it: boxes with textured faces, intersected by rays in closed form.
// The room is one box seen from inside (walls, floor, ceiling); each piece of furniture is a box
// seen from outside, rotated about z. Texture coordinates are metres along each face, so patterns
// keep their physical size on every surface.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "sim/texture.hpp"
#include "sim/world.hpp"

namespace fusionmap {

/// The nearest point of the scene's surfaces to a given point.
struct NearestSurface {
  double distance_m = 0.0;
  /// Which face: 0-5 the room's -x, +x, -y, +y, -z (floor), +z (ceiling); then 6 per piece of
  /// furniture in the world's order, the same -x .. +z in the piece's own frame.
  int face = -1;
  Eigen::Vector2d uv_m{0.0, 0.0};  ///< The nearest point's coordinates on that face, m (>= 0).
};

/// Where a ray meets the scene.
struct SurfaceHit {
  double t = 0.0;                 ///< Ray parameter: the hit is at origin + t * direction.
  int texture = -1;               ///< Index into Scene::textures().
  Eigen::Vector2d uv_m{0.0, 0.0};  ///< Texture coordinates on the face, m.
  Eigen::Vector3d n_in_map{0.0, 0.0, 1.0};  ///< Unit normal of the face, towards the viewer.
};

class Scene {
 public:
  explicit Scene(const WorldOptions& world);

  /// A ray origin with its coordinates in every box's frame, computed once for the many rays of a frame.
  struct Eye {
    Eigen::Vector3d p_in_map;
    std::vector<Eigen::Vector3d> p_in_box;  ///< [0] the room, then each piece of furniture.
    std::vector<int> boxes;                 ///< The furniture a ray of this eye may hit, in order.
  };
  Eye eye(const Eigen::Vector3d& origin_in_map) const;
  /// The rays of a pinhole camera: directions R_map_camera * (x, y, 1) with x in [x_min, x_max]
  /// and y in [y_min, y_max].
  struct Frustum {
    Eigen::Matrix3d R_map_camera = Eigen::Matrix3d::Identity();
    double x_min = -1, x_max = 1, y_min = -1, y_max = 1;
  };
  /// An eye for the rays of `frustum` only: the furniture wholly outside it is left out (exactly:
  /// no ray of the frustum can hit it), which makes a frame's rays cheaper.
  Eye eye(const Eigen::Vector3d& origin_in_map, const Frustum& frustum) const;

  /// The nearest hit along origin + t * dir (t > 0; dir need not be unit length). A ray from
  /// inside the room always hits something; returns false only for a ray starting outside it.
  bool intersect(const Eye& eye, const Eigen::Vector3d& dir_in_map, SurfaceHit& hit) const;
  bool intersect(const Eigen::Vector3d& origin_in_map, const Eigen::Vector3d& dir_in_map, SurfaceHit& hit) const {
    return intersect(eye(origin_in_map), dir_in_map, hit);
  }

  /// Distance from a point to the nearest surface of the scene (walls, floor, ceiling, furniture
  /// faces), m: how far a map point is from the truth.
  double distance_to_surface(const Eigen::Vector3d& p_in_map) const { return nearest_surface(p_in_map).distance_m; }
  /// The nearest face, the distance to it and where on it (for counting the surface a map covers).
  NearestSurface nearest_surface(const Eigen::Vector3d& p_in_map) const;

  const std::vector<TextureSampler>& textures() const { return textures_; }
  /// A point light near the ceiling's centre, for Lambertian shading.
  const Eigen::Vector3d& light_in_map() const { return light_in_map_; }

 private:
  struct Box {
    Eigen::Vector3d center;
    double cos_yaw = 1.0, sin_yaw = 0.0;  ///< Rotation of the box about z in map.
    Eigen::Vector3d half;
    Eigen::Vector3d uv_offset;  ///< Added to local coordinates to give face uv (the room: map coordinates).
    std::array<int, 6> face_texture;  ///< Faces -x, +x, -y, +y, -z, +z.
  };
  /// A ray's nearest face so far: its parameter, which box (-1: the room) and which face.
  struct FaceHit {
    double t = 0.0;
    int box = -1;
    int axis = -1;
    bool positive = false;
  };
  bool hit_room(const Eigen::Vector3d& p, const Eigen::Vector3d& d, FaceHit& hit) const;
  /// p: ray origin in the box's frame. Replaces hit when the box is hit nearer than hit.t.
  bool hit_box(int index, const Eigen::Vector3d& p, const Eigen::Vector3d& d, FaceHit& hit) const;
  static Eigen::Vector3d to_box(const Box& b, const Eigen::Vector3d& v_in_map) {
    return {b.cos_yaw * v_in_map.x() + b.sin_yaw * v_in_map.y(), -b.sin_yaw * v_in_map.x() + b.cos_yaw * v_in_map.y(),
            v_in_map.z()};
  }
  static Eigen::Vector3d to_map(const Box& b, const Eigen::Vector3d& v_in_box) {
    return {b.cos_yaw * v_in_box.x() - b.sin_yaw * v_in_box.y(), b.sin_yaw * v_in_box.x() + b.cos_yaw * v_in_box.y(),
            v_in_box.z()};
  }
  static void fill_face(const Box& b, const Eigen::Vector3d& p_local, int axis, bool positive, bool inside,
                        SurfaceHit& hit);

  Box room_;
  std::vector<Box> furniture_;
  std::vector<TextureSampler> textures_;
  Eigen::Vector3d light_in_map_;
};

}  // namespace fusionmap
