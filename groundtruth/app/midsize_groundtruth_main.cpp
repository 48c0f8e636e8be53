// midsize-groundtruth: the ground-truth camera system on its own
// (docs/groundtruth.md).
//
//   midsize-groundtruth check [--config FILE]          cameras and coverage
//   midsize-groundtruth eval [--config FILE] [--json] [--dump DIR]
//                                                      accuracy against the exact state
//   midsize-groundtruth calibrate [--config FILE] [--offset M] [--angle DEG] [--json]
//                                                      camera poses from the field markings
//
// Exit status: 0 fine; 1 the accuracy misses the goals (eval); 2 bad set-up or arguments.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "midsize/cli/cli.hpp"
#include "midsize/cli/progress.hpp"
#include "midsize/groundtruth/calibration.hpp"
#include "midsize/groundtruth/evaluation.hpp"
#include "midsize/sim/match_loader.hpp"
#include "midsize/sim/testing/scripts.hpp"
#include "midsize/sim/simulation.hpp"

namespace gt = midsize::groundtruth;
namespace ms = midsize::sim;

int main(int argc, char** argv) {
  CLI::App app{"midsize-groundtruth: overhead cameras, marker detection, accuracy"};
  midsize::cli::follow_convention(app, "midsize-groundtruth");
  app.require_subcommand(1);
  std::string config = ms::default_config_dir() + "/matches/default.yaml";
  CLI::App* check = app.add_subcommand("check", "the cameras and whether they see the field");
  check->add_option("--config", config, "match file (default: matches/default.yaml of the config folder)");
  CLI::App* eval = app.add_subcommand("eval", "static and dynamic accuracy against the truth");
  eval->add_option("--config", config, "match file (default: matches/default.yaml of the config folder)");
  bool json = false, quiet = false;
  std::string dump;
  int static_frames = 300;
  double dynamic_s = 60.0;
  eval->add_flag("--json", json, "one JSON object");
  midsize::cli::add_quiet_flag(*eval, quiet);
  eval->add_option("--dump", dump,
                   "folder for the raw, classified and annotated images of a frame");
  eval->add_option("--static-frames", static_frames, "frames of the static test")
      ->capture_default_str();
  eval->add_option("--dynamic-s", dynamic_s, "sim seconds of the dynamic test")
      ->capture_default_str();
  CLI::App* calib = app.add_subcommand("calibrate", "estimate each camera's pose from the lines");
  calib->add_option("--config", config, "match file (default: matches/default.yaml of the config folder)");
  double offset_m = 0.15, angle_deg = 2.0;
  calib->add_option("--offset", offset_m, "how far the starting guess is off, m")
      ->capture_default_str();
  calib->add_option("--angle", angle_deg, "how far the guess is turned (yaw and tilt), deg")
      ->capture_default_str();
  calib->add_flag("--json", json, "one JSON object");
  midsize::cli::add_quiet_flag(*calib, quiet);
  calib
      ->add_option("--static-frames", static_frames, "frames of the static test with the estimates")
      ->capture_default_str();
  if (auto exit_code = midsize::cli::parse(app, argc, argv)) return *exit_code;

  const ms::LoadResult loaded = ms::load_match_file(config);
  if (!loaded) {
    std::cerr << "midsize-groundtruth: " << loaded.error().message() << "\n";
    return 2;
  }
  const ms::MatchModel& model = *loaded;
  midsize::Result<std::unique_ptr<gt::System>> created = gt::System::create(model);
  if (!created) {
    std::cerr << "midsize-groundtruth: " << created.error().message() << "\n";
    return 2;
  }
  std::unique_ptr<gt::System>& system = *created;
  if (check->parsed()) {
    for (const gt::Camera& c : system->cameras()) {
      std::printf("camera %d at (%.2f, %.2f, %.2f) m, %dx%d px, f %.1f px, k1 %.3f k2 %.3f\n",
                  c.id(), c.position().x(), c.position().y(), c.position().z(), c.width(),
                  c.height(), c.focal_px(), c.k1(), c.k2());
    }
    std::printf("the cameras see the whole %s field (%.1f m x %.1f m) at marker height\n",
                model.field.preset.c_str(), model.field.length_m, model.field.width_m);
    return 0;
  }
  if (calib->parsed()) {
    nlohmann::json cams = nlohmann::json::array();
    std::vector<gt::Camera> estimates;
    for (const gt::Camera& c : system->cameras()) {
      const auto r = gt::calibrate(*system, c.id(), gt::perturbed(c, offset_m, angle_deg));
      if (!r) {
        std::cerr << "midsize-groundtruth: " << r.error().message() << "\n";
        return 1;
      }
      estimates.push_back(r->estimate);
      cams.push_back({{"camera", c.id()},
                      {"junctions", r->junctions_found},
                      {"reprojection_rms_px", r->reprojection_rms_px},
                      {"position_error_cm", r->position_error_cm},
                      {"rotation_error_deg", r->rotation_error_deg}});
    }
    // the pipeline with the estimated cameras, against the exact state
    system->use_detection_cameras(estimates);
    midsize::cli::Progress progress("midsize-groundtruth: static test", static_cast<std::uint64_t>(static_frames),
                                    "frames", quiet);
    const gt::Accuracy with = gt::evaluate_static(*system, model, static_frames,
                                                  [&](std::uint64_t done, std::uint64_t) { progress.update(done); });
    progress.finish();
    const nlohmann::json out = {{"guess_offset_m", offset_m},
                                {"guess_angle_deg", angle_deg},
                                {"cameras", cams},
                                {"static_with_estimated_cameras", with.to_json()}};
    if (json) {
      std::printf("%s\n", out.dump(2).c_str());
    } else {
      for (const auto& c : cams) {
        std::printf(
            "camera %d: %d junctions, reprojection %.3f px, position off by %.2f cm, "
            "orientation by %.3f deg\n",
            c["camera"].get<int>(), c["junctions"].get<int>(),
            c["reprojection_rms_px"].get<double>(), c["position_error_cm"].get<double>(),
            c["rotation_error_deg"].get<double>());
      }
      std::printf("detecting with the estimates: %s\n", with.summary().c_str());
    }
    return 0;
  }
  std::optional<midsize::cli::Progress> progress;
  auto report = [&](const char* label, const char* unit) -> midsize::ProgressFn {
    return [&progress, label, unit, quiet](std::uint64_t done, std::uint64_t total) {
      if (!progress) progress.emplace(label, total, unit, quiet);
      progress->update(done);
    };
  };
  const gt::Accuracy st =
      gt::evaluate_static(*system, model, static_frames, report("midsize-groundtruth: static test", "frames"));
  progress.reset();  // finishes its line
  const gt::Accuracy dy =
      gt::evaluate_dynamic(*system, model, dynamic_s, report("midsize-groundtruth: dynamic test", "cycles"));
  progress.reset();
  nlohmann::json out = {{"match", config},
                        {"cameras", system->cameras().size()},
                        {"static", st.to_json()},
                        {"dynamic", dy.to_json()}};
  if (!dump.empty()) {
    // a frame of a match in progress: 4 s of the chase script
    ms::Simulation sim(model);
    ms::ScriptedPlayers players(model, ms::ScriptKind::kChase);
    for (int c = 0; c < static_cast<int>(4.0 / model.rates.control_cycle_s); ++c) {
      players.command_all(sim);
      sim.advance_cycle();
    }
    const gt::Frame frame = system->capture(sim.state(), 0);
    std::error_code ec;
    std::filesystem::create_directories(dump, ec);
    std::vector<std::string> files;
    for (std::size_t c = 0; c < system->cameras().size(); ++c) {
      const int cam = static_cast<int>(c);
      const std::string stem = dump + "/camera" + std::to_string(c);
      const bool ok = cv::imwrite(stem + "_raw.png", system->raw_image(cam)) &&
                      cv::imwrite(stem + "_classified.png", system->classified_image(cam)) &&
                      cv::imwrite(stem + "_annotated.png", system->annotated_image(cam, frame));
      if (!ok) {
        std::cerr << "midsize-groundtruth: cannot write the images into " << dump << "\n";
        return 2;
      }
      for (const char* kind : {"_raw.png", "_classified.png", "_annotated.png"}) {
        files.push_back(stem + kind);
      }
    }
    out["dump"] = files;
  }
  // the goals (docs/groundtruth.md): dynamic max errors, false positives and negatives
  const nlohmann::json& d = out["dynamic"];
  const bool met =
      d["pos_err_max_cm"].get<double>() <= 2.0 && d["orient_err_max_deg"].get<double>() <= 1.0 &&
      d["robot_fp_pct"].get<double>() <= 0.05 && d["ball_fp_pct"].get<double>() <= 0.05 &&
      d["robot_fn_pct"].get<double>() <= 0.5 && d["ball_fn_pct"].get<double>() <= 0.5 &&
      d["identity_swaps"].get<int>() == 0 && out["static"]["identity_swaps"].get<int>() == 0;
  out["goals_met"] = met;
  if (json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("static   %s\n", st.summary().c_str());
    std::printf("dynamic  %s\n", dy.summary().c_str());
    std::printf("goals %s\n", met ? "met" : "missed");
  }
  return met ? 0 : 1;
}
