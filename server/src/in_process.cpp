#include "midsize/server/in_process.hpp"

#include <cmath>
#include <vector>

#include "midsize/proto/frame.hpp"
#include "midsize/server/wire.hpp"
#include "midsize/sim/simulation.hpp"

namespace midsize::server {

struct InProcessMatch::Impl {
  explicit Impl(const sim::MatchModel& m)
      : model(m),
        world(m),
        ref(m),
        info(wire::match_info(m, sim::MatchMode::kSync)),
        owner(m.robots.size(), nullptr),
        answered(m.robots.size(), ~0ULL),
        total_cycles(
            static_cast<std::uint64_t>(std::llround(m.duration_s / m.rates.control_cycle_s))) {
    world.set_step_observer(&ref);
    wire::to_wire(ref.state(), v1::GAME_STATE_PRE_GAME, referee_wire);
  }

  class Link;

  /// Sync: the cycle advances once every claimed robot has answered it.
  void maybe_advance() {
    if (!started || ended()) return;
    for (std::size_t r = 0; r < owner.size(); ++r) {
      if (owner[r] != nullptr && answered[r] != world.state().cycle) return;
    }
    world.advance_cycle();
    after_referee();
  }
  bool ended() const { return world.state().cycle >= total_cycles || ref.game_over(); }

  /// Keeps the referee's decisions and the state the next percepts carry.
  void after_referee() {
    for (referee::Event& e : ref.take_events()) referee_log.push_back(std::move(e));
    wire::to_wire(ref.state(), ended() ? v1::GAME_STATE_ENDED : v1::GAME_STATE_RUNNING,
                  referee_wire);
  }

  const sim::MatchModel& model;
  sim::Simulation world;
  referee::Referee ref;
  v1::RefereeState referee_wire;
  std::vector<referee::Event> referee_log;
  v1::MatchInfo info;
  std::vector<Link*> owner;             // by RobotId; nullptr: unclaimed
  std::vector<std::uint64_t> answered;  // last cycle each robot answered
  std::uint64_t total_cycles;
  bool started = false;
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
    if (claim.robot < 0) return refuse(claim.refusal, claim.message);
    const int team = claim.team;
    const int robot = claim.robot;
    if (m_->owner[static_cast<std::size_t>(robot)] != nullptr) {
      return refuse(v1::ERROR_CODE_ROBOT_CLAIMED, "player " + std::to_string(who.number) + " of '" +
                                                      who.team +
                                                      "' is controlled by another transport");
    }
    robot_ = robot;
    m_->owner[static_cast<std::size_t>(robot)] = this;
    welcome_.Clear();
    welcome_.set_protocol_version(proto::kProtocolVersion);
    welcome_.set_team(static_cast<std::uint32_t>(team));
    welcome_.set_number(who.number);
    *welcome_.mutable_match() = m_->info;
    welcome_.mutable_match()->set_sim_time_s(m_->world.state().time_s);
    bool all = true;
    for (const Link* o : m_->owner) all = all && o != nullptr;
    if (all && !m_->started) {
      m_->started = true;
      m_->ref.start(m_->world);
      m_->after_referee();
    }
    return std::nullopt;
  }

  const v1::Welcome& welcome() const override { return welcome_; }

  client::Received next_percept(v1::Percept& out, std::chrono::milliseconds) override {
    if (robot_ < 0 || m_->ended()) return client::Received::kClosed;
    const std::uint64_t cycle = m_->world.state().cycle;
    if (!m_->started || delivered_ == cycle) return client::Received::kTimeout;
    out.Clear();
    wire::to_wire(m_->world.percept(sim::RobotId{static_cast<std::uint8_t>(robot_)}),
                  m_->referee_wire, out);
    delivered_ = cycle;
    return client::Received::kEnvelope;
  }

  bool send(const v1::Command& c) override {
    if (robot_ < 0 || !m_->started || m_->ended()) return false;
    const sim::CommandResult r =
        m_->world.submit(sim::RobotId{static_cast<std::uint8_t>(robot_)}, wire::from_wire(c));
    if (auto refusal = wire::command_refusal(r)) refuse(v1::ERROR_CODE_BAD_COMMAND, *refusal);
    if (c.cycle() == m_->world.state().cycle) {
      m_->answered[static_cast<std::size_t>(robot_)] = c.cycle();
      m_->maybe_advance();
    }
    return true;
  }

  const std::optional<v1::Error>& last_error() const override { return last_error_; }

 private:
  std::optional<std::string> refuse(v1::ErrorCode code, const std::string& message) {
    v1::Error e;
    e.set_code(code);
    e.set_message(message);
    last_error_ = e;
    return message;
  }

  void release() {
    if (robot_ < 0) return;
    const auto r = static_cast<std::size_t>(robot_);
    m_->owner[r] = nullptr;
    m_->world.submit(m_->model.robots[r].id, sim::Command{});  // it stops
    robot_ = -1;
    m_->maybe_advance();  // no longer waited for
  }

  std::shared_ptr<Impl> m_;
  int robot_ = -1;
  std::uint64_t delivered_ = ~0ULL;  // cycle whose percept this transport has handed out
  v1::Welcome welcome_;
  std::optional<v1::Error> last_error_;
};

InProcessMatch::InProcessMatch(const sim::MatchModel& model)
    : impl_(std::make_shared<Impl>(model)) {}
InProcessMatch::~InProcessMatch() = default;

std::unique_ptr<client::Transport> InProcessMatch::transport() {
  return std::make_unique<Impl::Link>(impl_);
}

const sim::WorldState& InProcessMatch::state() const { return impl_->world.state(); }
const referee::State& InProcessMatch::referee_state() const { return impl_->ref.state(); }
const std::vector<referee::Event>& InProcessMatch::referee_events() const {
  return impl_->referee_log;
}

}  // namespace midsize::server
