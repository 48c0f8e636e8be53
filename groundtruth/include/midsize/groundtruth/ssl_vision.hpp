#pragma once
/// SSL-Vision–compatible output of the ground truth (docs/groundtruth.md):
/// one SSL_WrapperPacket datagram per camera and frame, geometry every
/// few seconds, over UDP.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "midsize/groundtruth/groundtruth.hpp"
#include "ssl_vision.pb.h"

namespace midsize::groundtruth {

/// The SSL detection frame of one camera: cyan robots as blue, magenta as
/// yellow; mm and radians; t_capture is the sim time.
SSL_DetectionFrame to_ssl(const CameraFrame& frame, std::uint64_t frame_number,
                          double capture_time_s, const sim::MatchModel& model);
/// The field and the cameras' calibration.
SSL_GeometryData ssl_geometry(const sim::MatchModel& model, const std::vector<Camera>& cameras);

class SslVisionSender {
 public:
  /// Opens the UDP socket; or why it cannot.
  static Result<std::unique_ptr<SslVisionSender>> open(const SslVisionTarget& target);
  ~SslVisionSender();
  /// A datagram per camera of the frame, and the geometry every 45th frame.
  void send(const Frame& frame, const sim::MatchModel& model, const std::vector<Camera>& cameras);
  std::uint64_t datagrams_sent() const;
  std::uint64_t send_errors() const;

 private:
  SslVisionSender();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace midsize::groundtruth
