#pragma once
// The renderer of one camera (internal to groundtruth/).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "midsize/groundtruth/camera.hpp"
#include "midsize/groundtruth/groundtruth.hpp"
#include "midsize/sim/match_model.hpp"
#include "midsize/sim/world_state.hpp"

namespace midsize::groundtruth::detail {

using Colour = std::array<double, 3>;  // BGR, 0..255 under nominal light

extern const Colour kCarpet, kLineWhite, kOutside, kGoal, kBallOrange, kTeamCyan, kTeamMagenta,
    kCodeYellow, kCodeBlue, kPlate, kSide;

/// Brightness factor at a field point: 1 ± variation, smooth over the field.
double illumination(double x_m, double y_m, double variation);

class CameraRenderer {
 public:
  CameraRenderer(const sim::MatchModel& model, const Camera& camera, std::uint64_t seed);
  void render(const sim::WorldState& w, std::uint64_t frame_number, const ImageOptions& options,
              cv::Mat& out) const;

 private:
  Colour floor_colour(const Eigen::Vector2d& p) const;

  const sim::MatchModel& model_;
  const Camera& camera_;
  std::vector<Eigen::Vector3f> rays_;  // per pixel centre, world direction
  cv::Mat background_;                 // the static field, lit
  std::vector<std::int8_t> noise_;     // Gaussian samples, read at a per-frame offset
  std::uint64_t noise_seed_ = 0;
};

/// The colour classes of the lookup table.
enum ColourClass : std::uint8_t {
  kNone = 0,
  kClassBall,
  kClassCyan,
  kClassMagenta,
  kClassYellow,
  kClassBlue,
  kClassCount
};

/// A 32×32×32 table over (B, G, R) / 8: each colour's class.
struct ColourTable {
  std::vector<std::uint8_t> cls = std::vector<std::uint8_t>(32 * 32 * 32, kNone);
  std::uint8_t at(const cv::Vec3b& c) const {
    return cls[(c[0] >> 3) << 10 | (c[1] >> 3) << 5 | (c[2] >> 3)];
  }
};

/// Hue windows (degrees), minimum saturation and value per class: the
/// calibration (System::Impl::calibrate_colours measures them).
struct ClassWindow {
  double hue_lo = 0, hue_hi = 0, min_saturation = 2, min_value = 2;
};
ColourTable build_colour_table(const ClassWindow (&windows)[kClassCount]);

struct Hsv {
  double h = 0, s = 0, v = 0;  // degrees, 0..1, 0..1
};
Hsv to_hsv(double b, double g, double r);  // from 0..1

}  // namespace midsize::groundtruth::detail
