#include "detail/model_checks.hpp"

#include <algorithm>

namespace midsize::sim::detail {

std::optional<std::string> field_problem(const FieldDef& f) {
  std::optional<std::string> problem;
  auto need = [&](bool ok, const char* why) {
    if (!ok && !problem) problem = why;
  };
  need(f.goal_width_m + 2.0 * f.post_size_m < f.width_m,
       "the field is narrower than its goal (goal_width_m + 2 post_size_m >= width_m)");
  need(f.goal_area_width_m <= f.penalty_area_width_m,
       "the goal area is wider than the penalty area");
  need(f.goal_area_depth_m <= f.penalty_area_depth_m,
       "the goal area is deeper than the penalty area");
  need(f.goal_width_m <= f.goal_area_width_m, "the goal is wider than the goal area");
  need(f.penalty_area_width_m <= f.width_m, "the penalty area is wider than the field");
  need(2.0 * f.penalty_area_depth_m < f.length_m,
       "the two penalty areas overlap (2 penalty_area_depth_m >= length_m)");
  need(f.penalty_mark_distance_m < f.half_length(),
       "the penalty mark lies beyond the half-way line");
  need(f.centre_circle_radius_m < f.half_width(), "the centre circle does not fit the field width");
  need(f.goal_depth_m < f.boundary_m,
       "the goal nets reach beyond the safety barrier (goal_depth_m >= boundary_m)");
  need(f.line_width_m < f.goal_area_depth_m, "lines are wider than the goal area is deep");
  return problem;
}

std::optional<std::string> robot_type_problem(const RobotTypeDef& t) {
  std::optional<std::string> problem;
  auto need = [&](bool ok, const char* why) {
    if (!ok && !problem) problem = why;
  };
  need(2.0 * t.chamfer_m < std::min(t.length_m, t.width_m), "chamfer_m is too large for the body");
  // Box2D needs arms with an area: a handler reaching nowhere is a degenerate polygon
  need(t.handler_depth_m >= 0.01, "the handler reaches less than 1 cm in front of the body");
  need(t.handler_mouth_m <= t.width_m, "the handler mouth is wider than the body");
  need(t.handler_throat_m <= t.handler_mouth_m, "the handler throat is wider than its mouth");
  need(t.handler_throat_m < t.width_m - 2.0 * t.chamfer_m,
       "the handler throat is wider than the body's flat front");
  need(t.max_reverse_speed_mps <= t.max_speed_mps, "max_reverse_speed_mps exceeds max_speed_mps");
  need(t.pan_limit_rad == 0.0 || t.pan_speed_radps > 0.0,
       "a camera that pans (pan_limit_deg > 0) needs pan_speed_dps > 0");
  return problem;
}

}  // namespace midsize::sim::detail
