// midsize-agilo: the AGILO-style bot (agents/include/midsize/agents/agilo.hpp).
#include <numbers>

#include "bot_main.hpp"
#include "midsize/agents/agilo.hpp"

int main(int argc, char** argv) {
  using namespace midsize::agents;
  return app::bot_main(
      argc, argv, "midsize-agilo",
      [](const std::vector<double>& g) -> std::optional<Bot::BrainFactory> {
        if (g.empty())
          return Bot::BrainFactory([](const Roster& r) { return agilo::make_brain(r); });
        if (g.size() != 3) return std::nullopt;
        const agilo::PoseGoal goal{{g[0], g[1]}, g[2] * std::numbers::pi / 180.0, 0.0};
        return Bot::BrainFactory([goal](const Roster& r) { return agilo::make_brain(r, goal); });
      },
      "X,Y,DEG: only drive to this pose (m, m, degrees) and stay");
}
