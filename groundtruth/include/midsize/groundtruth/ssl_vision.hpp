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
/// yellow; mm and radians; the two times in seconds, as given.
SSL_DetectionFrame to_ssl(const CameraFrame& frame, std::uint64_t frame_number,
                          double t_capture_s, double t_sent_s, const sim::MatchModel& model);
/// The field and the cameras' calibration; the lens as ssl-vision's legacy
/// one-coefficient model (legacy_distortion), which its receivers undistort with.
SSL_GeometryData ssl_geometry(const sim::MatchModel& model, const std::vector<Camera>& cameras);
/// The coefficient `a` of ssl-vision's legacy lens model, ru = rd (1 + a rd^2)
/// in normalized coordinates, fitted by least squares to the camera's radial
/// model over the whole image (>= 0: ssl-vision ignores a <= 0).
double legacy_distortion(const Camera& camera);
/// How far (px, worst over the image) undistorting with the legacy model and
/// coefficient `a` lands from the camera's exact undistortion.
double legacy_residual_px(const Camera& camera, double a);

class SslVisionSender {
 public:
  /// Opens the UDP socket; or why it cannot.
  static Result<std::unique_ptr<SslVisionSender>> open(const SslVisionTarget& target);
  ~SslVisionSender();
  /// A datagram per camera of the frame, and the geometry every 45th frame;
  /// `captured_unix_s`: when the frame's physics step was taken (Unix time).
  void send(const Frame& frame, const sim::MatchModel& model, const std::vector<Camera>& cameras,
            double captured_unix_s);
  std::uint64_t datagrams_sent() const;
  std::uint64_t send_errors() const;

 private:
  SslVisionSender();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace midsize::groundtruth
