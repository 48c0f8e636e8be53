#include "midsize/agents/bot.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <cstdlib>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <vector>

namespace midsize::agents {

Bot::Bot(const v1::Welcome& welcome, const BrainFactory& brain, BotOptions options)
    : roster_(Roster::of(welcome)),
      options_(options),
      belief_(welcome, options.sensors),
      perception_only_(welcome, options.sensors),
      inbox_(roster_.others(), options.sensors.radio_timeout_s),
      team_(roster_),
      brain_(brain(roster_)),
      session_ms_(static_cast<std::uint32_t>(std::llround(welcome.match().sim_time_s() * 1000.0))) {
  team_.coordinator().set_radio(options.radio);
  std::vector<std::string> types;
  for (const auto& [number, mate] : roster_.members) types.push_back(mate.type.name());
  auto models = TeamTimeModels::named(options.time_model, types);
  if (!models) throw std::invalid_argument("--time-model: " + models.error().message());
  team_.coordinator().set_time_models(std::make_shared<const TeamTimeModels>(std::move(*models)));
  const std::optional<Strategy> strategy = strategy_named(options.coordination);
  if (!strategy) throw std::invalid_argument("--coordination: no strategy named '" + options.coordination + "'");
  team_.coordinator().set_strategy(*strategy);
  team_.coordinator().set_failure_prediction(options.failure_prediction);
  if (options.teammate_estimate_noise > 0)
    team_.coordinator().set_estimate_noise(options.teammate_estimate_noise,
                                           options.teammate_estimate_noise_seed ^ (0x9e37ULL * roster_.number));
  // every model too, for the telemetry's record of what each would have done
  // and the explicit strategy's message (a type without a learned model
  // leaves that model out); not loaded where neither needs them
  if (!options.record_strategies && *strategy != Strategy::kExplicit) return;
  std::vector<std::shared_ptr<const TeamTimeModels>> all;
  for (const std::string& name : time_model_names()) {
    auto m = TeamTimeModels::named(name, types);
    all.push_back(m ? std::make_shared<const TeamTimeModels>(std::move(*m)) : nullptr);
  }
  team_.coordinator().set_all_time_models(std::move(all));
}

v1::Command Bot::step(const v1::Percept& p) {
  belief_.update(p);
  // the radio-free belief and the times in the radio message cost a bot's
  // cycle: kept only where a strategy that needs them is played or recorded
  const Strategy playing = team_.coordinator().strategy();
  if (playing == Strategy::kImplicitNoComm || options_.record_strategies) perception_only_.update(p);
  if (options_.radio) {
    // in send-time and sender order, whatever order they arrived in: the
    // belief fuses them one by one, and must come out the same every run
    std::vector<const v1::RadioMessage*> inbox;
    for (const v1::RadioMessage& m : p.radio()) inbox.push_back(&m);
    std::sort(inbox.begin(), inbox.end(), [](const v1::RadioMessage* a, const v1::RadioMessage* b) {
      return std::make_tuple(a->send_time_s(), a->sender_number(), a->sequence()) <
             std::make_tuple(b->send_time_s(), b->sender_number(), b->sequence());
    });
    for (const v1::RadioMessage* mp : inbox) {
      const v1::RadioMessage& m = *mp;
      if (auto heard = inbox_.accept(m, p.sim_time_s())) {
        belief_.hear(*heard, m.send_time_s());
        team_.coordinator().heard(*heard, m.send_time_s());
      }
    }
  }
  plan_ = team_.plan(Knowledge{belief_, perception_only_}, p.referee(), coordination_,
                     options_.telemetry && options_.record_strategies ? &would_go_ : nullptr);
  const Situation situation{belief_, roster_, coordination_, plan_, p};
  Action a = brain_->act(situation);
  // the referee's word over the brain's
  if (plan_.rules.stand_still) a.v_mps = a.omega_radps = 0;
  if (!plan_.rules.may_kick) a.kick_speed_mps = 0;
  // the referee holds a set piece's ball fixed on its spot: a robot with that
  // ball in front cannot turn away near it (the handler hooks it), so it
  // backs off first
  if (plan_.rules.set_piece && !plan_.kicker) {
    const Eigen::Vector3d pose = belief_.own_pose();
    const Eigen::Vector2d to_spot = plan_.rules.spot - pose.head<2>();
    const double off =
        std::remainder(std::atan2(to_spot.y(), to_spot.x()) - pose.z(), 2 * std::numbers::pi);
    if (to_spot.norm() < 0.5 * roster_.me().type.length_m() + 0.7 && std::abs(off) < 1.0) {
      a.v_mps = -0.6;
      a.omega_radps = 0;
    }
  }
  const v1::RobotTypeParams& type = roster_.me().type;
  auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };

  v1::Command c;
  c.set_cycle(p.cycle());
  c.set_v_mps(std::clamp(finite(a.v_mps), -type.max_reverse_speed_mps(), type.max_speed_mps()));
  c.set_omega_radps(
      std::clamp(finite(a.omega_radps), -type.max_omega_radps(), type.max_omega_radps()));
  c.set_kick_speed_mps(std::clamp(finite(a.kick_speed_mps), 0.0, type.kick_max_speed_mps()));
  c.set_pan_rad(std::clamp(finite(a.pan_rad), -type.pan_limit_rad(), type.pan_limit_rad()));
  if (options_.radio && p.sim_time_s() - last_sent_s_ >= options_.radio_interval_s - 1e-6) {
    v1::SharedBelief m = belief_.to_shared();
    m.set_sequence(++sequence_);
    m.set_session_ms(session_ms_);
    m.set_intention(plan_.intention);
    if (team_.coordinator().strategy() == Strategy::kExplicit || options_.record_strategies)
      for (std::uint32_t ms : team_.coordinator().own_times_ms(belief_)) m.add_approach_times_ms(ms);
    std::string payload = encode(m);
    radio_bytes_ += payload.size();
    c.set_radio_payload(std::move(payload));
    team_.coordinator().sent(m, p.sim_time_s());
    last_sent_s_ = p.sim_time_s();
  }
  if (options_.telemetry) {
    v1::Telemetry t;
    belief_.fill(t);
    t.set_intention(plan_.intention);
    for (const Candidate& k : coordination_.times) {
      v1::TeammateTime* tt = t.add_times();
      tt->set_number(k.number);
      tt->set_time_s(k.time_s);
    }
    t.set_interceptor(coordination_.interceptor);
    t.set_would_go(would_go_.go);
    t.set_would_go_judged(would_go_.judged);
    brain_->fill(t);
    c.set_telemetry(t.SerializeAsString());
  }
  return c;
}

RunResult run(client::Transport& transport, const Bot::BrainFactory& brain,
              const RunOptions& options) {
  RunResult result;
  std::unique_ptr<Bot> bot;
  bool ended = false;
  // joins (again), with doubling back-off while the server cannot be reached,
  // is full for now, or (re-joining) has not yet seen the old session close
  auto join = [&](bool again) -> bool {
    auto backoff = options.first_backoff;
    for (int attempt = 1;; ++attempt) {
      const auto err = transport.join(options.who);
      if (!err) {
        if (options.report) {
          const v1::Welcome& w = transport.welcome();
          options.report(std::string(again ? "joined again" : "joined") + " match '" + w.match().name() +
                         "' as " + options.who.team + " #" + std::to_string(options.who.number) +
                         (attempt > 1 ? " (attempt " + std::to_string(attempt) + ")" : ""));
        }
        return true;
      }
      const std::optional<v1::Error>& refusal = transport.last_error();
      const bool transient =
          refusal && (refusal->code() == v1::ERROR_CODE_SERVER_FULL ||
                      (again && refusal->code() == v1::ERROR_CODE_ROBOT_CLAIMED));
      if (refusal && !transient) {
        // what the user gave is wrong (token, team or number, robot type):
        // bad input, as every program says it; anything else: the work failed
        const auto code = refusal->code();
        result.exit_code = code == v1::ERROR_CODE_BAD_TOKEN || code == v1::ERROR_CODE_UNKNOWN_ROBOT ||
                                   code == v1::ERROR_CODE_TYPE_MISMATCH
                               ? 2
                               : 1;
        result.message = "refused by the server: " + *err;
        return false;
      }
      if (attempt >= options.max_connect_attempts) {
        result.exit_code = 3;
        result.message =
            "cannot reach the server after " + std::to_string(attempt) + " attempts: " + *err;
        return false;
      }
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(2000));
    }
  };
  if (!join(false)) return result;
  try {
    bot = std::make_unique<Bot>(transport.welcome(), brain, options.bot);
  } catch (const std::exception& e) {
    result.exit_code = 1;
    result.message = e.what();
    return result;
  }
  v1::Percept percept;
  for (;;) {
    const client::Received r = transport.next_percept(percept, options.percept_timeout);
    if (r == client::Received::kEnvelope) {
      const v1::RefereeState& ref = percept.referee();
      // the server closes every session once the match is over; the last
      // percept may come just before the referee says so
      ended = ref.phase() == v1::MATCH_PHASE_ENDED || ref.state() == v1::GAME_STATE_ENDED ||
              ref.command() == v1::REFEREE_COMMAND_END_GAME ||
              ref.command() == v1::REFEREE_COMMAND_GAMEOVER ||
              (ref.phase() == v1::MATCH_PHASE_SECOND_HALF && ref.half_time_left_s() <= 0.25);
      transport.send(bot->step(percept));
      ++result.cycles;
      continue;
    }
    if (r == client::Received::kTimeout && result.cycles == 0) continue;  // before the kick-off
    // paused, or a sync cycle waiting for another robot: the server's
    // heartbeats say it is alive, and the robot stays claimed
    if (r == client::Received::kTimeout && transport.heard_within(options.percept_timeout)) {
      continue;
    }
    if (ended || transport.match_ended())
      break;  // the server closes the match's sessions at its end
    // the connection dropped (or went silent): claim the robot again
    ++result.reconnects;
    if (!join(true)) break;
  }
  result.radio = bot->radio();
  if (result.exit_code == 0) result.message = "played " + std::to_string(result.cycles) + " cycles";
  return result;
}

}  // namespace midsize::agents
