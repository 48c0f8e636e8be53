#pragma once
/// What the web monitor's page is told (docs/monitor.md): the hello a new
/// viewer gets, one frame, one event — JSON text, lengths in metres, angles
/// in radians, times in sim seconds, rounded to a millimetre (a milliradian).
/// The match server and the replay player both speak it, so the page cannot
/// tell a live match from a recording except by the hello's "source".

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "midsize/v1/midsize.pb.h"
#include "midsize/v1/team.pb.h"

namespace midsize::wire {

struct MonitorSource {
  bool replay = false;               // a recording (seek, no placing) or a live match
  double first_s = 0.0, last_s = 0.0;  // replays: the recorded span
  double set_piece_keep_away_m = 3.0;  // opponents from the ball at a set piece
  double dropped_ball_keep_away_m = 1.0;
};

/// The hello: the match (field, teams, robots and their footprints), what may
/// be controlled, and the events so far (replays: all of them, for the timeline).
std::string monitor_hello(const v1::MatchInfo& match, const MonitorSource& source,
                          const std::vector<v1::MatchEvent>& events);

/// One event as the page gets it.
std::string monitor_event(const v1::MatchEvent& event);

/// The telemetry a robot (team, number) reported last, or nullptr.
using TelemetryOf = std::function<const v1::Telemetry*(std::uint32_t team, std::uint32_t number)>;

/// One frame: the truth (ball, robots, referee, score, the set-piece spot),
/// each robot's reported belief and intention, and the cameras' detections
/// when there are any (nullptr: none).
std::string monitor_frame(const v1::WorldFrame& frame, const TelemetryOf& telemetry,
                          const v1::GroundTruthFrame* detections);

}  // namespace midsize::wire
