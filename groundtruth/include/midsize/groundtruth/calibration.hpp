#pragma once
/// Camera pose from the field markings (docs/groundtruth.md, "Calibration"):
/// the line junctions a camera sees are found in its image near where a
/// rough guess of its pose puts them, refined by fitting the two lines, and
/// the pose is solved from them with OpenCV's solvePnP (intrinsics and lens
/// distortion known, as from a lens calibration).

#include <optional>
#include <string>
#include <vector>

#include "midsize/groundtruth/groundtruth.hpp"

namespace midsize::groundtruth {

/// A field point where two painted lines meet (z = 0).
struct Junction {
  std::string name;
  double x_m = 0, y_m = 0;
};
std::vector<Junction> field_junctions(const sim::FieldDef& field);

struct CalibrationResult {
  Camera estimate;
  int junctions_found = 0;
  double reprojection_rms_px = 0;
  double position_error_cm = 0;   // against the exact camera
  double rotation_error_deg = 0;  // the angle between estimated and exact orientation
};

/// Estimates camera `camera` of `system` from an image of the empty field,
/// starting from `guess`; or why not (too few junctions seen).
Result<CalibrationResult> calibrate(System& system, int camera, const Camera& guess);

/// `exact` moved and turned the way a tape-measure installation might be off:
/// `offset_m` along x and y and half of it in height, `angle_deg` of yaw and tilt.
Camera perturbed(const Camera& exact, double offset_m, double angle_deg);

}  // namespace midsize::groundtruth
