#include "midsize/groundtruth/camera.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace midsize::groundtruth {

Camera::Camera(int id, const sim::CameraDef& def, int width_px, int height_px)
    : id_(id), width_(width_px), height_(height_px), k1_(def.k1), k2_(def.k2) {
  f_ = 0.5 * width_px / std::tan(0.5 * def.fov_deg * std::numbers::pi / 180.0);
  cx_ = 0.5 * width_px;
  cy_ = 0.5 * height_px;
  c_ = {def.x_m, def.y_m, def.height_m};
  const double yaw = def.yaw_deg * std::numbers::pi / 180.0;
  // looking straight down: image right along the yaw, image down 90° clockwise of it
  r_.row(0) << std::cos(yaw), std::sin(yaw), 0.0;
  r_.row(1) << std::sin(yaw), -std::cos(yaw), 0.0;
  r_.row(2) << 0.0, 0.0, -1.0;
}

Camera::Camera(int id, int width_px, int height_px, double focal_px, double k1, double k2,
               const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position)
    : id_(id),
      width_(width_px),
      height_(height_px),
      f_(focal_px),
      cx_(0.5 * width_px),
      cy_(0.5 * height_px),
      k1_(k1),
      k2_(k2),
      c_(position),
      r_(rotation) {}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = r_ * (p - c_);
  if (q.z() <= 1e-6) return std::nullopt;
  const double x = q.x() / q.z(), y = q.y() / q.z();
  const double r2 = x * x + y * y;
  const double d = 1.0 + k1_ * r2 + k2_ * r2 * r2;
  return Eigen::Vector2d{f_ * x * d + cx_, f_ * y * d + cy_};
}

bool Camera::in_image(const Eigen::Vector2d& px, double margin) const {
  return px.x() >= margin && px.y() >= margin && px.x() <= width_ - margin &&
         px.y() <= height_ - margin;
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& d) const {
  const double rd = d.norm();
  if (rd < 1e-12) return d;
  double r = rd;
  for (int k = 0; k < 20; ++k) {
    const double r2 = r * r;
    const double g = r * (1.0 + k1_ * r2 + k2_ * r2 * r2) - rd;
    const double dg = 1.0 + 3.0 * k1_ * r2 + 5.0 * k2_ * r2 * r2;
    const double step = g / dg;
    r -= step;
    if (std::abs(step) < 1e-13) break;
  }
  return d * (r / rd);
}

Eigen::Vector3d Camera::ray(double u, double v) const {
  const Eigen::Vector2d n = undistort({(u - cx_) / f_, (v - cy_) / f_});
  return r_.transpose() * Eigen::Vector3d{n.x(), n.y(), 1.0};
}

std::optional<Eigen::Vector2d> Camera::to_field(double u, double v, double z_m) const {
  const Eigen::Vector3d d = ray(u, v);
  if (std::abs(d.z()) < 1e-9) return std::nullopt;
  const double t = (z_m - c_.z()) / d.z();
  if (t <= 0) return std::nullopt;
  return Eigen::Vector2d{c_.x() + t * d.x(), c_.y() + t * d.y()};
}

double Camera::metres_per_px(double u, double v, double z_m) const {
  const auto a = to_field(u, v, z_m), b = to_field(u + 1.0, v, z_m), c = to_field(u, v + 1.0, z_m);
  if (!a || !b || !c) return 0.0;
  return 0.5 * ((*b - *a).norm() + (*c - *a).norm());
}

std::vector<Camera> cameras_of(const sim::GroundTruthDef& def) {
  std::vector<Camera> out;
  for (std::size_t k = 0; k < def.cameras.size(); ++k) {
    out.emplace_back(static_cast<int>(k), def.cameras[k], def.image_width_px, def.image_height_px);
  }
  return out;
}

std::optional<std::string> coverage_problem(const std::vector<Camera>& cameras,
                                            const sim::FieldDef& field, double z_m,
                                            double pattern_radius_m) {
  if (cameras.empty()) return std::string("no cameras: nothing of the field is seen");
  const double hx = field.half_length(), hy = field.half_width();
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  int uncovered = 0;
  const double step = 0.05;
  for (double x = -hx; x <= hx + 1e-9; x += step) {
    for (double y = -hy; y <= hy + 1e-9; y += step) {
      bool seen = false;
      for (const Camera& c : cameras) {
        // the whole marker pattern must be in the image
        bool whole = true;
        for (int k = 0; k < 8 && whole; ++k) {
          const double a = k * std::numbers::pi / 4.0;
          const auto px = c.project(
              {x + pattern_radius_m * std::cos(a), y + pattern_radius_m * std::sin(a), z_m});
          whole = px && c.in_image(*px, 1.0);
        }
        if (whole) {
          seen = true;
          break;
        }
      }
      if (!seen) {
        ++uncovered;
        lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
        lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
      }
    }
  }
  if (uncovered == 0) return std::nullopt;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "the cameras leave part of the field unseen at marker height %.2f m: %d points "
                "of the 5 cm grid between x %.2f .. %.2f m and y %.2f .. %.2f m",
                z_m, uncovered, lo_x, hi_x, lo_y, hi_y);
  return std::string(buf);
}

}  // namespace midsize::groundtruth
