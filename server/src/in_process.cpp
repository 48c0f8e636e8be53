#include "midsize/server/in_process.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "midsize/match/match_core.hpp"
#include "midsize/proto/frame.hpp"
#include "midsize/wire/convert.hpp"
#include "midsize/wire/recorder.hpp"
#include "midsize/sim/format.hpp"

namespace midsize::server {

struct InProcessMatch::Impl {
  Impl(const sim::MatchModel& m, const std::string& record_dir)
      : model(m),
        core(m),
        info(wire::match_info(m, sim::MatchMode::kSync)),
        owner(m.robots.size(), nullptr),
        answered(m.robots.size(), ~0ULL),
        total_cycles(
            static_cast<std::uint64_t>(std::llround(m.duration_s / m.rates.control_cycle_s))) {
    core.set_input_log([this](const sim::WorldState& w, const v1::InputRecord& in) {
      if (recorder) recorder->input(w, in);
    });
    core.set_command_results([this](sim::RobotId robot, const sim::CommandResult& r) {
      if (auto refusal = wire::command_refusal(r)) refuse_command(robot, *refusal);
    });
    wire::to_wire(core.referee().state(), v1::GAME_STATE_PRE_GAME, referee_wire);
    if (m.groundtruth.live) {
      // as in the server, inline; no SSL-Vision datagrams from an in-process match
      if (auto err = core.enable_cameras({})) throw std::runtime_error("ground truth: " + *err);
    }
    if (!record_dir.empty()) {
      Result<std::unique_ptr<wire::Recorder>> opened =
          wire::Recorder::open(record_dir, m, info, sim::MatchMode::kSync, 1.0, "in-process match");
      if (!opened) throw std::runtime_error(opened.error().message());
      recorder = std::move(*opened);
      record_path = recorder->path();
    }
  }
  ~Impl() { finish_recording(); }

  class Link;
  /// Tells the robot's transport what the core refused of its command.
  void refuse_command(sim::RobotId robot, const std::string& refusal);

  /// Sync: the cycle advances once every claimed robot has answered it.
  void maybe_advance() {
    if (!started || ended()) return;
    for (std::size_t r = 0; r < owner.size(); ++r) {
      if (owner[r] != nullptr && answered[r] != core.state().cycle) return;
    }
    core.advance_cycle();
    after_referee();
    record_world();
    if (match::Cameras* gt = core.cameras()) {
      for (const v1::GroundTruthRecord& rec : gt->process()) {
        if (recorder) recorder->groundtruth(core.state(), rec);
      }
    }
    if (ended()) {
      emit(v1::EVENT_KIND_MATCH_ENDED, std::nullopt,
           "match over after " + sim::format_number(core.state().time_s) + " s");
      finish_recording();
    }
  }
  bool ended() const { return core.state().cycle >= total_cycles || core.game_over(); }

  void start() {
    started = true;
    emit(v1::EVENT_KIND_MATCH_STARTED, std::nullopt, "every robot claimed");
    core.start();
    after_referee();
    record_world();
  }

  /// Keeps the referee's decisions and the state the next percepts carry.
  void after_referee() {
    for (referee::Event& e : core.take_referee_events()) {
      if (recorder) {
        v1::MatchEvent ev;
        wire::to_wire(e, core.state(), ev);
        recorder->event(core.state(), ev);
      }
      referee_log.push_back(std::move(e));
    }
    wire::to_wire(core.referee().state(), ended() ? v1::GAME_STATE_ENDED : v1::GAME_STATE_RUNNING,
                  referee_wire);
  }

  // --- recording (as the server records: docs/recording.md) -------------------

  void emit(v1::EventKind kind, std::optional<sim::RobotId> robot, const std::string& text) {
    if (!recorder) return;
    v1::MatchEvent ev;
    wire::to_event(model, core.state(), kind, robot, text, ev);
    recorder->event(core.state(), ev);
  }

  void record_world() {
    if (!recorder) return;
    frame.Clear();
    wire::to_wire(model, core.state(), referee_wire, frame);
    frame.SerializeToString(&bytes);
    recorder->world(core.simulation(), bytes);
  }

  void record_percept(int robot, const v1::Percept& p) {
    if (!recorder) return;
    p.SerializeToString(&bytes);
    recorder->percept(core.state(), static_cast<std::size_t>(robot), bytes);
  }

  void finish_recording() {
    if (!recorder) return;
    recorder->flush();
    if (recorder->error()) record_error = recorder->error();
    record_path = recorder->finish(core.referee().state().score[0], core.referee().state().score[1]);
    recorder.reset();
  }

  const sim::MatchModel& model;
  match::MatchCore core;  // the match: simulation, referee, cameras
  v1::RefereeState referee_wire;
  std::vector<referee::Event> referee_log;
  v1::MatchInfo info;
  std::vector<Link*> owner;             // by RobotId; nullptr: unclaimed
  std::vector<std::uint64_t> answered;  // last cycle each robot answered
  std::uint64_t total_cycles;
  bool started = false;
  std::unique_ptr<wire::Recorder> recorder;
  std::optional<std::string> record_error;  // why the log is incomplete, once finished
  std::string record_path;
  v1::WorldFrame frame;           // scratch for the world records
  std::string bytes;
};

class InProcessMatch::Impl::Link : public client::Transport {
 public:
  explicit Link(std::shared_ptr<Impl> m) : m_(std::move(m)) {}
  ~Link() override { release(); }

  std::optional<std::string> join(const client::AgentIdentity& who) override {
    release();
    const sim::MatchModel& model = m_->model;
    const std::string tokens[2] = {model.teams[0].token, model.teams[1].token};
    const wire::AgentClaim claim =
        wire::resolve_agent(model, tokens, who.team, who.number, who.token, who.robot_type);
    if (!claim.robot) return refuse(claim.refusal, claim.message);
    const int team = claim.team->value;
    const int robot = claim.robot->value;
    if (m_->owner[static_cast<std::size_t>(robot)] != nullptr) {
      return refuse(v1::ERROR_CODE_ROBOT_CLAIMED, "player " + std::to_string(who.number) + " of '" +
                                                      who.team +
                                                      "' is controlled by another transport");
    }
    robot_ = robot;
    m_->owner[static_cast<std::size_t>(robot)] = this;
    m_->emit(v1::EVENT_KIND_ROBOT_CLAIMED, claim.robot, "in-process transport");
    welcome_.Clear();
    welcome_.set_protocol_version(proto::kProtocolVersion);
    welcome_.set_team(static_cast<std::uint32_t>(team));
    welcome_.set_number(who.number);
    *welcome_.mutable_match() = m_->info;
    welcome_.mutable_match()->set_sim_time_s(m_->core.state().time_s);
    bool all = true;
    for (const Link* o : m_->owner) all = all && o != nullptr;
    if (all && !m_->started) m_->start();
    return std::nullopt;
  }

  const v1::Welcome& welcome() const override { return welcome_; }

  client::Received next_percept(v1::Percept& out, std::chrono::milliseconds) override {
    if (robot_ < 0 || m_->ended()) return client::Received::kClosed;
    const std::uint64_t cycle = m_->core.state().cycle;
    if (!m_->started || delivered_ == cycle) return client::Received::kTimeout;
    out.Clear();
    wire::to_wire(m_->core.percept(sim::RobotId{static_cast<std::uint8_t>(robot_)}),
                  m_->referee_wire, out);
    const match::Cameras* gt = m_->core.cameras();
    if (gt && m_->model.groundtruth.global_state && gt->latest()) {
      *out.mutable_global_state() = *gt->latest();
    }
    m_->record_percept(robot_, out);
    delivered_ = cycle;
    return client::Received::kEnvelope;
  }

  bool send(const v1::Command& c) override {
    if (robot_ < 0 || !m_->started || m_->ended()) return false;
    // staged: takes effect at the cycle boundary, in robot-id order
    m_->core.apply_command(sim::RobotId{static_cast<std::uint8_t>(robot_)}, c);
    if (c.cycle() == m_->core.state().cycle) {
      m_->answered[static_cast<std::size_t>(robot_)] = c.cycle();
      m_->maybe_advance();
    }
    return true;
  }

  const std::optional<v1::Error>& last_error() const override { return last_error_; }
  bool match_ended() const override { return m_->ended(); }

  std::optional<std::string> refuse(v1::ErrorCode code, const std::string& message) {
    v1::Error e;
    e.set_code(code);
    e.set_message(message);
    last_error_ = e;
    return message;
  }

 private:
  void release() {
    if (robot_ < 0) return;
    const auto r = static_cast<std::size_t>(robot_);
    m_->owner[r] = nullptr;
    m_->core.apply_stop(m_->model.robots[r].id);  // it stops
    robot_ = -1;
    m_->maybe_advance();  // no longer waited for
  }

  std::shared_ptr<Impl> m_;
  int robot_ = -1;
  std::uint64_t delivered_ = ~0ULL;  // cycle whose percept this transport has handed out
  v1::Welcome welcome_;
  std::optional<v1::Error> last_error_;
};

void InProcessMatch::Impl::refuse_command(sim::RobotId robot, const std::string& refusal) {
  if (Link* link = owner[robot.value]) link->refuse(v1::ERROR_CODE_BAD_COMMAND, refusal);
}

InProcessMatch::InProcessMatch(const sim::MatchModel& model, const std::string& record_dir)
    : impl_(std::make_shared<Impl>(model, record_dir)) {}
InProcessMatch::~InProcessMatch() { impl_->finish_recording(); }

std::unique_ptr<client::Transport> InProcessMatch::transport() {
  return std::make_unique<Impl::Link>(impl_);
}

const sim::WorldState& InProcessMatch::state() const { return impl_->core.state(); }
const referee::State& InProcessMatch::referee_state() const {
  return impl_->core.referee().state();
}
const std::vector<referee::Event>& InProcessMatch::referee_events() const {
  return impl_->referee_log;
}
const std::string& InProcessMatch::record_path() const { return impl_->record_path; }
const std::string& InProcessMatch::finish_recording() {
  impl_->finish_recording();
  return impl_->record_path;
}
const std::optional<std::string>& InProcessMatch::record_error() const {
  return impl_->record_error;
}

}  // namespace midsize::server
