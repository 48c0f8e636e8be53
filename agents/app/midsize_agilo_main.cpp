// midsize-agilo: the AGILO-style bot (agents/include/midsize/agents/agilo.hpp).
#include <numbers>

#include "bot_main.hpp"
#include "midsize/agents/agilo.hpp"
#include "midsize/agents/match.hpp"

int main(int argc, char** argv) {
  using namespace midsize::agents;
  std::string refine = "off", assert_subgoals = "off";
  return app::bot_main(
      argc, argv, "midsize-agilo",
      [&](const std::vector<double>& g) -> std::optional<Bot::BrainFactory> {
        if (g.empty()) return brain_factory(BotKind::kAgilo, {refine == "on", assert_subgoals == "on"});
        if (g.size() != 3) return std::nullopt;
        const agilo::PoseGoal goal{{g[0], g[1]}, g[2] * std::numbers::pi / 180.0, 0.0};
        return Bot::BrainFactory([goal](const Roster& r) { return agilo::make_brain(r, goal); });
      },
      "X,Y,DEG: only drive to this pose (m, m, degrees) and stay", [&](CLI::App& app) {
        app.add_option("--refine", refine,
                       "on: choose the heading and speed at the ball by subgoal refinement with the type's "
                       "learned goToPose and dribbleBall models (docs/bots.md); off: behind the ball along the shot")
            ->check(CLI::IsMember({"on", "off"}))
            ->capture_default_str();
        app.add_option("--assert", assert_subgoals,
                       "on: where the type's learned collision tree predicts the approach bumps the ball, drive "
                       "through an asserted subgoal (docs/bots.md); off: the hand-written way-point round the ball")
            ->check(CLI::IsMember({"on", "off"}))
            ->capture_default_str();
      });
}
