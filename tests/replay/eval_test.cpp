// midsize-replay eval on a scripted in-process recording whose telemetry is
// synthetic: every figure the report gives is known from the script.

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <numbers>
#include <opencv2/videoio.hpp>

#include "match_fixtures.hpp"
#include "midsize/replay/analysis.hpp"
#include "midsize/replay/eval.hpp"
#include "midsize/replay/render.hpp"
#include "midsize/server/in_process.hpp"
#include "midsize/v1/team.pb.h"

namespace fs = std::filesystem;
namespace mr = midsize::replay;
namespace v1 = midsize::v1;
using midsize::client::AgentIdentity;
using midsize::client::Received;
using namespace std::chrono_literals;

namespace {

// 50 ms cycles: phase A is cycles 0..199 (the ball lies free at the centre,
// nobody moves, blue reports scripted telemetry); phase B is cycles 200..399
// (blue 3 drives into the ball and pushes it; no telemetry).
const std::string kMatch = R"(match: {seed: 11, duration_s: 20}
field: {preset: msl}
referee: {mode: off}
radio: {quality: 1.0, min_interval_s: 0.1}
teams:
  - name: blue
    robots:
      - {number: 1, type: agilo, start: [-8.5, 0, 0]}
      - {number: 2, type: agilo, start: [-4, 3, 0]}
      - {number: 3, type: sparrow, start: [-1.0, 0, 0]}
  - name: red
    robots: [{number: 1, type: agilo, start: [6, -4, 180]}]
)";
constexpr int kPhaseA = 200;
constexpr double kPoseOffsetM = 0.1;
constexpr double kHeadingOffsetRad = 0.05;
constexpr double kBallOffsetM = 0.2;
constexpr int kRadioBytes = 20;

struct ScriptedMatch {
  std::string log_path;
  int first_touch_cycle = -1;  // blue 3 reached the ball
  std::uint64_t blue_radio_messages = 0;
};

v1::Telemetry telemetry_for(int number, std::uint64_t cycle, const midsize::sim::WorldState& w,
                            std::size_t robot_index) {
  v1::Telemetry t;
  const auto& truth = w.robots[robot_index].pose;
  t.mutable_own_pose()->set_x(truth.x + kPoseOffsetM);
  t.mutable_own_pose()->set_y(truth.y);
  t.mutable_own_pose()->set_theta(truth.theta + kHeadingOffsetRad);
  if (number == 1) {
    t.set_intention(v1::INTENTION_GOALIE);
    return t;
  }
  if (number == 2) {
    t.set_ball_known(true);
    t.mutable_ball()->mutable_position()->set_x(w.ball.position.x);
    t.mutable_ball()->mutable_position()->set_y(w.ball.position.y + kBallOffsetM);
  }
  const std::uint64_t phase = cycle % 10;
  // in the second half of phase A the lone approacher alternates: blue 2 in
  // phases 0..3, blue 3 in 4..6 (both in 7, 8, nobody in 9, as before)
  const bool late = cycle >= kPhaseA / 2;
  const bool approach = number == 2 ? (late ? phase <= 3 || phase == 7 || phase == 8 : phase <= 8)
                                    : (late ? phase >= 4 && phase <= 8 : phase == 7 || phase == 8);
  t.set_intention(approach ? v1::INTENTION_APPROACH_BALL : v1::INTENTION_SUPPORT);
  if (phase == 9) t.set_intention(v1::INTENTION_SUPPORT);
  for (std::uint32_t mate : {2u, 3u}) {
    v1::TeammateTime* tt = t.add_times();
    tt->set_number(mate);
    tt->set_time_s(mate == 2 ? 1.0 : 2.0);
  }
  t.set_interceptor(number == 3 && cycle % 5 == 0 ? 3 : 2);
  return t;
}

ScriptedMatch run_scripted_match(const fs::path& dir) {
  const midsize::sim::MatchModel model = midsize::test::load_or_fail(kMatch);
  midsize::server::InProcessMatch match(model, dir.string());
  ScriptedMatch out;
  std::unique_ptr<midsize::client::Transport> links[4];
  const char* teams[4] = {"blue", "blue", "blue", "red"};
  const std::uint32_t numbers[4] = {1, 2, 3, 1};
  for (int k = 0; k < 4; ++k) {
    links[k] = match.transport();
    EXPECT_FALSE(links[k]->join(AgentIdentity{teams[k], numbers[k], "", "eval", ""}));
  }
  v1::Percept p;
  for (bool running = true; running;) {
    for (int k = 0; k < 4 && running; ++k) {
      if (links[k]->next_percept(p, 0ms) != Received::kEnvelope) {
        running = false;
        break;
      }
      const std::uint64_t cycle = p.cycle();
      v1::Command c;
      c.set_cycle(cycle);
      if (k < 3 && cycle < kPhaseA) {
        c.set_telemetry(telemetry_for(static_cast<int>(numbers[k]), cycle, match.state(), k)
                            .SerializeAsString());
        if (cycle % 2 == 0) {
          c.set_radio_payload(std::string(kRadioBytes, 'b'));
          ++out.blue_radio_messages;
        }
      }
      if (k == 2 && cycle >= kPhaseA) c.set_v_mps(0.5);       // blue 3 into the ball
      if (k == 3 && cycle == 5) c.set_telemetry("\xff\xff");  // not a Telemetry message
      if (k == 2 && out.first_touch_cycle < 0 && match.state().ball.touching_robots != 0) {
        out.first_touch_cycle = static_cast<int>(cycle);
      }
      links[k]->send(c);
    }
  }
  out.log_path = match.record_path();
  return out;
}

class Eval : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("midsize_eval_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    scripted_ = run_scripted_match(dir_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static mr::MatchEvaluation evaluate() {
    auto log = midsize::wire::LogReader::open(scripted_.log_path);
    EXPECT_TRUE(log) << log.error().message();
    return log ? mr::evaluate(*log) : mr::MatchEvaluation{};
  }
  static inline fs::path dir_;
  static inline ScriptedMatch scripted_;
};

}  // namespace

TEST_F(Eval, TheInProcessRecordingIsWholeAndReSimulatesExactly) {
  ASSERT_FALSE(scripted_.log_path.empty());
  EXPECT_NE(scripted_.log_path.find("_0-0.mslog"), std::string::npos) << scripted_.log_path;
  auto log = midsize::wire::LogReader::open(scripted_.log_path);
  ASSERT_TRUE(log) << log.error().message();
  const mr::ValidationResult v = mr::validate(*log);
  EXPECT_TRUE(v.identical) << v.message;
  EXPECT_EQ(v.cycles_checked, 401u);  // cycle 0 and the 400 that followed
}

TEST_F(Eval, BeliefErrorsAreTheScriptedOffsets) {
  const mr::MatchEvaluation e = evaluate();
  ASSERT_EQ(e.robots.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    const mr::RobotEvaluation& r = e.robots[k];
    EXPECT_EQ(r.telemetry_cycles, static_cast<std::uint64_t>(kPhaseA)) << "blue " << r.number;
    EXPECT_NEAR(r.loc_err_mean_m, kPoseOffsetM, 1e-5);
    EXPECT_NEAR(r.loc_err_p95_m, kPoseOffsetM, 1e-5);
    EXPECT_NEAR(r.heading_err_mean_deg, kHeadingOffsetRad * 180 / std::numbers::pi, 1e-3);
  }
  EXPECT_EQ(e.robots[1].ball_belief_cycles, static_cast<std::uint64_t>(kPhaseA));
  EXPECT_NEAR(e.robots[1].ball_err_mean_m, kBallOffsetM, 1e-5);
  EXPECT_EQ(e.robots[2].ball_belief_cycles, 0u) << "blue 3 never claims to know the ball";
  EXPECT_EQ(e.robots[3].telemetry_cycles, 0u);
  EXPECT_EQ(e.robots[3].telemetry_unreadable, 1u);
}

TEST_F(Eval, InterceptorRatesAndAgreementCountFreeBallCycles) {
  const mr::MatchEvaluation e = evaluate();
  const mr::TeamEvaluation& blue = e.teams[0];
  EXPECT_EQ(blue.free_ball_cycles, static_cast<std::uint64_t>(kPhaseA));
  EXPECT_NEAR(blue.single_interceptor_rate, 0.7, 1e-9);  // phases 0..6 of every 10
  EXPECT_NEAR(blue.interceptors_2plus_rate, 0.2, 1e-9);  // phases 7, 8
  EXPECT_NEAR(blue.interceptors_0_rate, 0.1, 1e-9);      // phase 9
  EXPECT_NEAR(blue.agreement_rate, 0.8, 1e-9);           // blue 3 names itself every 5th
  // ten periods of the second half: to blue 3 in each, back to blue 2 in all but the first,
  // over 200 free-ball cycles of 0.05 s; two going or none in between passes over
  EXPECT_NEAR(blue.interceptor_switches_per_min, 19 / (200 * 0.05 / 60), 1e-9);
  EXPECT_EQ(e.teams[1].interceptor_switches_per_min, 0.0);
  EXPECT_EQ(e.teams[1].free_ball_cycles, 0u) << "red reports no telemetry";
}

TEST_F(Eval, PossessionIsTheTimeTheRobotHoldsTheBall) {
  ASSERT_GT(scripted_.first_touch_cycle, kPhaseA) << "blue 3 reached the ball";
  const mr::MatchEvaluation e = evaluate();
  const double after_touch_s = (400 - scripted_.first_touch_cycle) * 0.05;
  EXPECT_GT(e.robots[2].possession_s, 0.5 * after_touch_s);
  EXPECT_LE(e.robots[2].possession_s, after_touch_s + 0.05);
  for (int k : {0, 1, 3}) EXPECT_EQ(e.robots[k].possession_s, 0.0);
  EXPECT_DOUBLE_EQ(e.teams[0].possession_s, e.robots[2].possession_s);
}

TEST_F(Eval, RadioRateAndDeliveryComeFromTheTeamsCounters) {
  const mr::MatchEvaluation e = evaluate();
  const mr::TeamEvaluation& blue = e.teams[0];
  EXPECT_EQ(blue.radio_messages, scripted_.blue_radio_messages);
  EXPECT_DOUBLE_EQ(blue.radio_delivery_rate, 1.0);  // quality 1
  // 3 robots × 10 messages/s × 20 B over the first 10 s of a 20 s log
  EXPECT_NEAR(blue.radio_bytes_per_s, 3 * 10 * kRadioBytes * 10.0 / 20.0, 5.0);
  EXPECT_EQ(e.teams[1].radio_messages, 0u);
}

TEST_F(Eval, JsonAndTextCarryTheFigures) {
  const mr::MatchEvaluation e = evaluate();
  const nlohmann::json j = mr::to_json(e);
  EXPECT_EQ(j["match"]["teams"][0], "blue");
  EXPECT_EQ(j["robots"].size(), 4u);
  EXPECT_NEAR(j["teams"][0]["single_interceptor_rate"].get<double>(), 0.7, 1e-9);
  EXPECT_NEAR(j["teams"][0]["interceptor_switches_per_min"].get<double>(), 114.0, 1e-3);
  EXPECT_NEAR(j["robots"][1]["ball_err_mean_m"].get<double>(), 0.2, 1e-4);
  EXPECT_EQ(j["file"]["truncated"], false);
  const std::string text = mr::to_text(e);
  EXPECT_NE(text.find("blue 0:0 red"), std::string::npos) << text;
  EXPECT_NE(text.find("MATCH_STARTED"), std::string::npos) << text;
  EXPECT_NE(text.find("0.700"), std::string::npos) << text;
}

TEST_F(Eval, TheRenderedPictureShowsBeliefsWhereTheTelemetryPutsThem) {
  auto log = midsize::wire::LogReader::open(scripted_.log_path);
  ASSERT_TRUE(log) << log.error().message();
  mr::FrameWalker walker(*log);
  v1::WorldFrame frame;
  mr::Reports reports;
  while (walker.next(frame, reports) && frame.sim_time_s() < 5.0 - 1e-9) {
  }
  ASSERT_EQ(reports.size(), 3u) << "blue's three robots reported for this cycle";
  const v1::Telemetry& blue2 = reports.at({0, 2});
  EXPECT_EQ(blue2.intention(), v1::INTENTION_APPROACH_BALL);  // cycle 100: phase 0
  const cv::Mat img = mr::render_world(log->header().match(), frame, 1200, reports);
  const mr::FieldView view(log->header().match().field(), 1200);
  // blue 2's ring of the believed ball: 0.2 m beside the true ball, ball-sized
  const cv::Point2d c = view.to_px(blue2.ball().position().x(), blue2.ball().position().y());
  const int r = static_cast<int>(std::lround(0.11 * view.px_per_m));
  bool ring = false;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      const cv::Vec3b p = img.at<cv::Vec3b>(static_cast<int>(std::lround(c.y)) + dy,
                                            static_cast<int>(std::lround(c.x)) - r + dx);
      ring = ring || (p[2] > 200 && p[1] > 150 && p[0] > 60 && p[0] < 180);
    }
  }
  EXPECT_TRUE(ring) << "the believed ball's ring at its left edge";
  // inside the ring, away from blue 2's arrow (it comes from the upper left)
  const cv::Vec3b centre = img.at<cv::Vec3b>(static_cast<int>(std::lround(c.y + 0.5 * r)),
                                             static_cast<int>(std::lround(c.x + 0.5 * r)));
  const bool belief_colour =
      centre[2] > 200 && centre[1] > 150 && centre[0] > 60 && centre[0] < 180;
  EXPECT_FALSE(belief_colour) << "hollow: the field shows inside the ring";
}

TEST_F(Eval, RenderVideoWritesOneFramePerRecordedCycle) {
  auto log = midsize::wire::LogReader::open(scripted_.log_path);
  ASSERT_TRUE(log) << log.error().message();
  const std::string video = (dir_ / "span.mp4").string();
  const mr::VideoResult v = mr::render_video(*log, 1.0, 3.0, video, 640);
  ASSERT_FALSE(v.error) << *v.error;
  EXPECT_EQ(v.frames, 41u);  // 1.00, 1.05, ..., 3.00 s
  cv::VideoCapture in(video);
  ASSERT_TRUE(in.isOpened());
  EXPECT_EQ(static_cast<int>(in.get(cv::CAP_PROP_FRAME_WIDTH)), 640);
  int frames = 0;
  for (cv::Mat m; in.read(m);) ++frames;
  EXPECT_EQ(frames, 41);
  EXPECT_TRUE(mr::render_video(*log, 3.0, 1.0, video, 640).error);
  EXPECT_TRUE(mr::render_video(*log, 50.0, 60.0, video, 640).error) << "no frames there";
  EXPECT_TRUE(mr::render_video(*log, 0.0, 1.0, (dir_ / "no/such/dir/x.mp4").string(), 640).error);
}

/// What ffprobe (Debian's ffmpeg) says of a video's first stream: "codec,width,height,frames".
std::string probe(const std::string& video) {
  const std::string command = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                              "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" + video + "' 2>&1";
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    ::pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

TEST_F(Eval, RenderVideoWritesFormatsBrowsersPlayAndRefusesOthers) {
  auto log = midsize::wire::LogReader::open(scripted_.log_path);
  ASSERT_TRUE(log) << log.error().message();
  // H.264 in MP4 and VP9 in WebM, as ffprobe reads them; odd sides padded to even ones
  const std::string mp4 = (dir_ / "play.mp4").string(), webm = (dir_ / "play.webm").string();
  ASSERT_FALSE(mr::render_video(*log, 1.0, 2.0, mp4, 640).error);
  int width = 0, height = 0, frames = 0;
  char codec[16] = {};
  const std::string mp4_probe = probe(mp4);
  ASSERT_EQ(std::sscanf(mp4_probe.c_str(), "%15[^,],%d,%d,%d", codec, &width, &height, &frames), 4) << mp4_probe;
  EXPECT_STREQ(codec, "h264");
  EXPECT_EQ(width, 640);
  EXPECT_EQ(height % 2, 0);
  EXPECT_EQ(frames, 21);  // 1.00, 1.05, ..., 2.00 s
  log->rewind();
  std::uint64_t last_progress = 0;
  const mr::VideoResult w = mr::render_video(*log, 1.0, 2.0, webm, 501,
                                             [&](std::uint64_t done, std::uint64_t total) {
                                               EXPECT_EQ(total, 100u);
                                               EXPECT_GE(done, last_progress);
                                               last_progress = done;
                                             });
  ASSERT_FALSE(w.error) << *w.error;
  EXPECT_EQ(last_progress, 100u);
  const std::string webm_probe = probe(webm);
  EXPECT_EQ(webm_probe.rfind("vp9,502,", 0), 0u) << webm_probe << " (501 px padded to 502)";
  EXPECT_NE(webm_probe.find(",21"), std::string::npos) << webm_probe;
  // any other extension is refused, naming the two that are written
  log->rewind();
  const mr::VideoResult avi = mr::render_video(*log, 1.0, 2.0, (dir_ / "play.avi").string(), 640);
  ASSERT_TRUE(avi.error);
  EXPECT_NE(avi.error->find(".mp4 (H.264) or .webm (VP9), not '.avi'"), std::string::npos) << *avi.error;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "play.avi"));
}

/// The rows of a CSV table (no quoted separators in the columns read here).
std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

TEST_F(Eval, ExportWritesTheTelemetryAsCsvAndJsonLinesAlike) {
  auto log = midsize::wire::LogReader::open(scripted_.log_path);
  ASSERT_TRUE(log) << log.error().message();
  const fs::path csv = dir_ / "export_csv", jsonl = dir_ / "export_jsonl";
  const mr::ExportResult r = mr::export_tables(*log, csv.string(), jsonl.string());
  ASSERT_FALSE(r.error) << *r.error;
  EXPECT_EQ(r.files.size(), 18u);  // nine tables, two forms

  // one telemetry row per robot and cycle that reported (blue 1..3 for phase A; red's bytes are no Telemetry)
  const auto rows = read_csv(csv / "telemetry.csv");
  ASSERT_EQ(rows.size(), 1u + 3u * kPhaseA);
  const std::vector<std::string>& header = rows[0];
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  std::ifstream lines(jsonl / "telemetry.jsonl");
  std::vector<nlohmann::ordered_json> objects;  // read in the order written
  for (std::string line; std::getline(lines, line);) objects.push_back(nlohmann::ordered_json::parse(line));
  ASSERT_EQ(objects.size(), rows.size() - 1);
  std::map<std::uint64_t, double> ball_y;  // the true ball by cycle
  for (const auto& row : read_csv(csv / "world_ball.csv")) {
    if (row[0] != "cycle") ball_y[std::stoull(row[0])] = std::stod(row[3]);
  }
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto& row = rows[k];
    const nlohmann::ordered_json& o = objects[k - 1];
    ASSERT_EQ(o.size(), header.size());
    EXPECT_EQ(o.begin().key(), "cycle") << "the columns in their order";
    EXPECT_EQ(std::to_string(o["cycle"].get<std::uint64_t>()), row[column("cycle")]);
    const int number = std::stoi(row[column("number")]);
    EXPECT_EQ(o["number"].get<int>(), number);
    if (number == 1) {
      EXPECT_EQ(row[column("intention")], "INTENTION_GOALIE");
      EXPECT_EQ(row[column("ball_known")], "0");
      EXPECT_TRUE(o["ball_x_m"].is_null()) << "nothing believed: null, as the CSV's empty cell";
      EXPECT_EQ(row[column("ball_x_m")], "");
    }
    if (number == 2) {
      EXPECT_EQ(row[column("ball_known")], "1");
      const std::uint64_t cycle = std::stoull(row[column("cycle")]);
      ASSERT_TRUE(ball_y.count(cycle));
      EXPECT_NEAR(std::stod(row[column("ball_y_m")]) - ball_y[cycle], kBallOffsetM, 1e-9);
      EXPECT_DOUBLE_EQ(o["ball_y_m"].get<double>(), std::stod(row[column("ball_y_m")]));
      EXPECT_EQ(row[column("own_time_to_ball_s")], "1");
    }
    if (number == 3) {
      EXPECT_EQ(o["own_time_to_ball_s"].get<double>(), 2.0);
    }
    if (number != 1) {
      EXPECT_TRUE(row[column("interceptor")] == "2" || row[column("interceptor")] == "3");
    }
  }
  // whole numbers stay whole and unsigned: the world hash reads back exactly
  std::ifstream balls(jsonl / "world_ball.jsonl");
  std::string first;
  std::getline(balls, first);
  log->rewind();
  v1::LogRecord rec;
  while (log->next(rec) && !rec.has_world()) {
  }
  EXPECT_EQ(nlohmann::json::parse(first)["hash"].get<std::uint64_t>(), rec.world().hash());
  // no folder at all is refused
  log->rewind();
  EXPECT_TRUE(mr::export_tables(*log, "", "").error);
}

TEST(RenderLabels, StayInsideThePictureAndClearOfEachOtherAndOfWhatIsTaken) {
  const cv::Size image(400, 300);
  const std::vector<cv::Rect> taken = {{0, 0, 400, 24}};  // the status line
  std::vector<mr::LabelRequest> labels;
  // six robots crowded into the bottom-right corner, and one under the status line
  for (int k = 0; k < 6; ++k) labels.push_back({cv::Point(380 - 12 * (k % 3), 285 - 14 * (k / 3)), {70, 14}, 8});
  labels.push_back({cv::Point(200, 10), {70, 14}, 8});
  const std::vector<cv::Rect> where = mr::place_labels(image, labels, taken);
  ASSERT_EQ(where.size(), labels.size());
  const cv::Rect inside(0, 0, image.width, image.height);
  for (std::size_t a = 0; a < where.size(); ++a) {
    EXPECT_EQ((where[a] & inside), where[a]) << "label " << a << " leaves the picture";
    EXPECT_EQ(where[a].size(), labels[a].size);
    EXPECT_EQ((where[a] & taken[0]).area(), 0) << "label " << a << " covers the status line";
    for (std::size_t b = a + 1; b < where.size(); ++b)
      EXPECT_EQ((where[a] & where[b]).area(), 0) << "labels " << a << " and " << b << " overlap";
  }
  // with room, a label sits right of its robot, clear of it
  const auto free = mr::place_labels(image, {{cv::Point(100, 150), {40, 12}, 10}});
  EXPECT_EQ(free[0], cv::Rect(110, 144, 40, 12));
}

TEST_F(Eval, RenderDrawsATeamLegendInTheTeamsColours) {
  auto log = midsize::wire::LogReader::open(scripted_.log_path);
  ASSERT_TRUE(log) << log.error().message();
  mr::FrameWalker walker(*log);
  v1::WorldFrame frame;
  mr::Reports reports;
  ASSERT_TRUE(walker.next(frame, reports));
  const cv::Mat img = mr::render_world(log->header().match(), frame, 1200, {});
  // the legend's swatches, top right: the team colours (cyan and magenta, BGR)
  int cyan = 0, magenta = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = img.cols - 400; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      cyan += p == cv::Vec3b(230, 200, 0);
      magenta += p == cv::Vec3b(200, 0, 200);
    }
  }
  EXPECT_GT(cyan, 50) << "a cyan swatch for blue";
  EXPECT_GT(magenta, 50) << "a magenta swatch for red";
}
