// midsize-sparrow: the ULM-Sparrow-style bot (agents/include/midsize/agents/sparrow.hpp).
#include "bot_main.hpp"
#include "midsize/agents/sparrow.hpp"

int main(int argc, char** argv) {
  using namespace midsize::agents;
  return app::bot_main(
      argc, argv, "midsize-sparrow",
      [](const std::vector<double>& g) -> std::optional<Bot::BrainFactory> {
        if (g.empty())
          return Bot::BrainFactory([](const Roster& r) { return sparrow::make_brain(r); });
        if (g.size() != 2) return std::nullopt;
        const Eigen::Vector2d goal(g[0], g[1]);
        return Bot::BrainFactory([goal](const Roster& r) { return sparrow::make_brain(r, goal); });
      },
      "X,Y: only drive to this position (m) and stay");
}
