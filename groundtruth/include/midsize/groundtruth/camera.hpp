#pragma once
/// An overhead camera: a pinhole with radial distortion looking straight
/// down (docs/groundtruth.md). Pixel coordinates are continuous: pixel (i, j)
/// covers [i, i+1) × [j, j+1); +u to the right, +v down.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "midsize/sim/match_model.hpp"

namespace midsize::groundtruth {

class Camera {
 public:
  /// `def.fov_deg` is the opening angle along the image width of the
  /// undistorted pinhole: fx = (width / 2) / tan(fov / 2); square pixels.
  Camera(int id, const sim::CameraDef& def, int width_px, int height_px);
  /// Any pose: `rotation` turns field vectors into camera ones (rows: image
  /// right, image down, viewing direction), `position` is the lens centre (m).
  Camera(int id, int width_px, int height_px, double focal_px, double k1, double k2,
         const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position);

  int id() const { return id_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double focal_px() const { return f_; }
  double k1() const { return k1_; }
  double k2() const { return k2_; }
  const Eigen::Vector3d& position() const { return c_; }
  /// World-to-camera rotation (rows: image right, image down, viewing direction).
  const Eigen::Matrix3d& rotation() const { return r_; }

  /// The pixel a field point (m; z up from the floor) appears at; nullopt
  /// behind the camera. It may lie outside the image.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p) const;
  bool in_image(const Eigen::Vector2d& px, double margin_px = 0.0) const;
  /// The world direction of the ray through a pixel (not normalized; z = -1 scale).
  Eigen::Vector3d ray(double u, double v) const;
  /// Where the ray through a pixel meets the horizontal plane at height `z_m`.
  std::optional<Eigen::Vector2d> to_field(double u, double v, double z_m) const;
  /// Metres on the plane at `z_m` per pixel near (u, v).
  double metres_per_px(double u, double v, double z_m) const;
  /// Undistorts normalized image coordinates (Newton on the radius).
  Eigen::Vector2d undistort(const Eigen::Vector2d& d) const;

 private:

  int id_, width_, height_;
  double f_, cx_, cy_, k1_, k2_;
  Eigen::Vector3d c_;
  Eigen::Matrix3d r_;
};

/// The cameras of a match (one per CameraDef).
std::vector<Camera> cameras_of(const sim::GroundTruthDef& def);

/// Whether the cameras together see every point of the field (inside the
/// lines) at marker height `z_m` with the marker pattern whole, sampled
/// every 5 cm; the uncovered part in words, or nullopt when all is seen.
std::optional<std::string> coverage_problem(const std::vector<Camera>& cameras,
                                            const sim::FieldDef& field, double z_m,
                                            double pattern_radius_m);

}  // namespace midsize::groundtruth
