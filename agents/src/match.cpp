#include "midsize/agents/match.hpp"

#include <memory>
#include <stdexcept>

#include "midsize/agents/agilo.hpp"
#include "midsize/agents/sparrow.hpp"
#include "midsize/server/in_process.hpp"

namespace midsize::agents {

const char* bot_program(BotKind kind) {
  return kind == BotKind::kAgilo ? "midsize-agilo" : "midsize-sparrow";
}

BotKind bot_for_type(const std::string& name, bool guide_rail) {
  if (name.rfind("agilo", 0) == 0) return BotKind::kAgilo;
  if (name.rfind("sparrow", 0) == 0) return BotKind::kSparrow;
  return guide_rail ? BotKind::kAgilo : BotKind::kSparrow;
}

Bot::BrainFactory brain_factory(BotKind kind, BrainChoices choices) {
  if (kind == BotKind::kAgilo && (choices.refine || choices.assert_subgoals))
    return [choices](const Roster& r) {
      agilo::AgiloOptions options;
      const std::string& type = r.me().type.name();
      if (choices.refine) {
        auto models = ApproachModels::shipped(type);
        if (!models) throw std::invalid_argument("--refine on: " + models.error().message());
        options.refine = std::move(*models);
      }
      if (choices.assert_subgoals) {
        auto models = CollisionModels::shipped(type);
        if (!models) throw std::invalid_argument("--assert on: " + models.error().message());
        options.assert_subgoals = std::move(*models);
      }
      return agilo::make_brain(r, options);
    };
  if (kind == BotKind::kAgilo) return [](const Roster& r) { return agilo::make_brain(r); };
  return [](const Roster& r) { return sparrow::make_brain(r); };
}

std::vector<BotKind> bots_of(const sim::MatchModel& model) {
  std::vector<BotKind> out;
  for (const sim::RobotDef& r : model.robots) {
    const sim::RobotTypeDef& type = model.type_of(r.id);
    out.push_back(bot_for_type(type.name, type.handler == sim::BallHandler::kGuideRail));
  }
  return out;
}

InProcessResult play_in_process(const sim::MatchModel& model, const InProcessOptions& options) {
  const std::vector<BotKind> kinds = bots_of(model);
  server::InProcessMatch match(model, options.record_dir);
  std::vector<std::unique_ptr<client::Transport>> links;
  for (const sim::RobotDef& r : model.robots) {
    links.push_back(match.transport());
    const sim::TeamDef& team = model.teams[r.team.value];
    client::AgentIdentity who{team.name, static_cast<std::uint32_t>(r.number), team.token,
                              "in-process " + std::string(bot_program(kinds[r.id.value])), ""};
    if (auto err = links.back()->join(who)) throw std::runtime_error("in-process join: " + *err);
  }
  BotOptions bot_options = options.bot;
  bot_options.radio_interval_s = std::max(bot_options.radio_interval_s, model.radio.min_interval_s);
  std::vector<std::unique_ptr<Bot>> bots;
  for (std::size_t i = 0; i < links.size(); ++i)
    bots.push_back(
        std::make_unique<Bot>(links[i]->welcome(), brain_factory(kinds[i], options.brains), bot_options));
  InProcessResult result;
  v1::Percept percept;
  for (bool open = true; open;) {
    open = false;
    for (std::size_t i = 0; i < links.size(); ++i) {
      const client::Received r = links[i]->next_percept(percept, std::chrono::milliseconds(0));
      if (r == client::Received::kClosed) continue;
      open = true;
      if (r == client::Received::kEnvelope) links[i]->send(bots[i]->step(percept));
    }
  }
  result.sim_time_s = match.state().time_s;
  result.cycles = match.state().cycle;
  result.score[0] = static_cast<std::uint32_t>(match.referee_state().score[0]);
  result.score[1] = static_cast<std::uint32_t>(match.referee_state().score[1]);
  for (std::size_t i = 0; i < bots.size(); ++i) {
    const int team = model.robots[i].team.value;
    result.radio_bytes[team] += bots[i]->radio_bytes_sent();
    result.radio[team].accepted += bots[i]->radio().accepted;
    result.radio[team].garbage += bots[i]->radio().garbage;
    result.radio[team].stale += bots[i]->radio().stale;
  }
  result.log_path = match.finish_recording();
  result.record_error = match.record_error();
  return result;
}

}  // namespace midsize::agents
