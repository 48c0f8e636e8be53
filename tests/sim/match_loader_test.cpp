#include "midsize/sim/match_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "match_fixtures.hpp"
#include "midsize/sim/format.hpp"

namespace ms = midsize::sim;
using midsize::test::match_yaml;

namespace {

midsize::Error expect_refused(const std::string& yaml) {
  const ms::LoadResult r = ms::load_match_string(yaml);
  if (r) {
    ADD_FAILURE() << "expected an error";
    return {};
  }
  return r.error();
}

}  // namespace

TEST(MatchLoader, LoadsTheShippedDefaultMatchOnTheSeedLabField) {
  const ms::LoadResult r = ms::load_match_file(ms::default_config_dir() + "/matches/default.yaml");
  ASSERT_TRUE(r) << r.error().message();
  const ms::MatchModel& m = *r;
  EXPECT_EQ(m.field.preset, "seed-lab");
  EXPECT_DOUBLE_EQ(m.field.length_m, 10.4);
  EXPECT_DOUBLE_EQ(m.field.width_m, 6.4);
  ASSERT_EQ(m.robots.size(), 8u);
  EXPECT_EQ(m.teams[0].robots.size(), 4u);
  EXPECT_EQ(m.teams[1].robots.size(), 4u);
  EXPECT_EQ(m.rates.steps_per_cycle(), 5);
  // both shipped types are used and really differ
  ASSERT_EQ(m.robot_types.size(), 2u);
  EXPECT_NE(m.robot_types[0].max_speed_mps, m.robot_types[1].max_speed_mps);
  EXPECT_NE(m.robot_types[0].perception.fov_deg, m.robot_types[1].perception.fov_deg);
}

TEST(MatchLoader, MslPresetHasTheRulebookField) {
  const ms::MatchModel m = midsize::test::load_or_fail(match_yaml("[]", "[]"));
  EXPECT_DOUBLE_EQ(m.field.length_m, 18.0);
  EXPECT_DOUBLE_EQ(m.field.width_m, 12.0);
  EXPECT_DOUBLE_EQ(m.field.penalty_area_depth_m, 2.25);
  EXPECT_DOUBLE_EQ(m.field.goal_area_depth_m, 0.75);
}

TEST(MatchLoader, AnyFieldDimensionCanBeOverridden) {
  const ms::MatchModel m = midsize::test::load_or_fail(
      "field: {preset: msl, length_m: 14.0, width_m: 9.0}\nteams: [{robots: []}, {robots: []}]\n");
  EXPECT_DOUBLE_EQ(m.field.length_m, 14.0);
  EXPECT_DOUBLE_EQ(m.field.width_m, 9.0);
  EXPECT_DOUBLE_EQ(m.field.goal_width_m, 2.0);
}

TEST(MatchLoader, PerceptionOverridesApplyPerMatchAndPerRobot) {
  const ms::MatchModel m = midsize::test::load_or_fail(
      match_yaml("[{number: 1, type: agilo}, {number: 2, type: agilo, perception: {fov_deg: 360}}]",
                 "[]", "perception: {ball_sigma_m: 0.1}\n"));
  ASSERT_EQ(m.robots.size(), 2u);
  EXPECT_DOUBLE_EQ(m.robots[0].perception.fov_deg, 90.0);
  EXPECT_DOUBLE_EQ(m.robots[1].perception.fov_deg, 360.0);
  EXPECT_DOUBLE_EQ(m.robots[0].perception.ball_sigma_m, 0.1);
  EXPECT_DOUBLE_EQ(m.robot_types[0].perception.ball_sigma_m, 0.22);  // the type is untouched
}

TEST(MatchLoader, ATeamWithoutAGoalieSpreadsEveryRobotOverItsHalf) {
  const std::string robots = "[{number: 1, type: agilo}, {number: 2, type: agilo}, {number: 3, type: agilo}]";
  const ms::MatchModel keeper = midsize::test::load_or_fail(match_yaml(robots, "[]"));
  EXPECT_EQ(keeper.teams[0].goalie, ms::GoalieRule::kLowestNumber);
  EXPECT_NEAR(keeper.robots[0].start.x, -(keeper.field.half_length() - 0.5), 1e-9);  // on its goal line
  std::string yaml = match_yaml(robots, "[]");
  const std::size_t at = yaml.find("robots:");
  ASSERT_NE(at, std::string::npos);
  yaml.insert(at, "goalie: none, ");
  const ms::MatchModel none = midsize::test::load_or_fail(yaml);
  EXPECT_EQ(none.teams[0].goalie, ms::GoalieRule::kNone);
  for (const ms::RobotDef& r : none.robots) {
    EXPECT_LT(r.start.x, -0.5);  // in the own half
    EXPECT_GT(r.start.x, -0.8 * none.field.half_length());  // none on the goal line
  }
  yaml.replace(yaml.find("goalie: none"), 12, "goalie: nobody");
  const midsize::Error e = expect_refused(yaml);
  EXPECT_NE(e.reason.find(".goalie' is 'nobody', must be lowest or none"), std::string::npos) << e.reason;
  EXPECT_GT(e.line, 0);
}

// A team's colour, goalie rule, the match's and the referee's modes and a
// handler's kind are each one of a few names; another is refused naming them
// all, and two teams of one colour name it even when one has it by default.
TEST(MatchLoader, ANameNotAmongAKeysChoicesIsRefusedListingThem) {
  const std::string robots = "[{number: 1, type: agilo}]";
  std::string yaml = match_yaml(robots, "[{number: 1, type: agilo}]");
  yaml.replace(yaml.find("{name: a, "), 10, "{name: a, color: magenta, ");
  midsize::Error e = expect_refused(yaml);
  EXPECT_NE(e.reason.find("both teams have the colour magenta"), std::string::npos) << e.reason;
  yaml.replace(yaml.find("color: magenta"), 14, "color: yellow");
  e = expect_refused(yaml);
  EXPECT_NE(e.reason.find("'teams[0].color' is 'yellow', must be cyan or magenta"), std::string::npos) << e.reason;
  e = expect_refused("match: {seed: 7, mode: turbo}\nfield: {preset: msl}\nteams:\n  - {name: a, robots: []}\n  - {name: b, robots: []}\n");
  EXPECT_NE(e.reason.find("'match.mode' is 'turbo', must be sync or realtime"), std::string::npos) << e.reason;
  e = expect_refused(match_yaml(robots, "[]", "referee: {mode: strict}\n"));
  EXPECT_NE(e.reason.find("'referee.mode' is 'strict', must be active, passive or off"), std::string::npos) << e.reason;
  EXPECT_GT(e.line, 0);
}

TEST(MatchLoader, InlineTypeDerivesFromAShippedType) {
  const ms::MatchModel m = midsize::test::load_or_fail(
      "robot_types:\n  quick: {base: agilo, drive: {max_speed_mps: 1.9}}\n" +
      match_yaml("[{number: 3, type: quick}]", "[{number: 1, type: sparrow}]"));
  ASSERT_EQ(m.robots.size(), 2u);
  EXPECT_EQ(m.type_of(m.robots[0].id).name, "quick");
  EXPECT_DOUBLE_EQ(m.type_of(m.robots[0].id).max_speed_mps, 1.9);
  EXPECT_DOUBLE_EQ(m.type_of(m.robots[0].id).perception.fov_deg, 90.0);
}

TEST(MatchLoader, RobotsAreIndexedTeamZeroFirstInNumberOrder) {
  const ms::MatchModel m = midsize::test::load_or_fail(match_yaml(
      "[{number: 5, type: agilo}, {number: 2, type: agilo}]", "[{number: 1, type: sparrow}]"));
  ASSERT_EQ(m.robots.size(), 3u);
  EXPECT_EQ(m.robots[0].number, 2);
  EXPECT_EQ(m.robots[1].number, 5);
  EXPECT_EQ(m.robots[2].team.value, 1);
  EXPECT_EQ(m.robots[2].id.value, 2);
}

TEST(MatchLoader, UnknownKeyIsRefusedWithItsLine) {
  const midsize::Error e =
      expect_refused("match: {seed: 1}\nfield:\n  preset: msl\n  lenght_m: 3\n");
  EXPECT_EQ(e.file, "<string>");
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.reason.find("unknown key 'lenght_m'"), std::string::npos) << e.reason;
  EXPECT_NE(e.message().find("<string>:4:"), std::string::npos) << e.message();
}

TEST(MatchLoader, NegativeMassIsRefused) {
  const midsize::Error e =
      expect_refused("robot_types:\n  heavy:\n    base: agilo\n    body: {mass_kg: -3}\n" +
                     match_yaml("[{number: 1, type: heavy}]", "[]"));
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.reason.find("mass_kg' is -3, must be > 0"), std::string::npos) << e.reason;
}

TEST(MatchLoader, AHandlerThatReachesNowhereIsRefused) {
  // a zero-depth guide rail would be a degenerate Box2D polygon (found by the log-reader fuzzer)
  const midsize::Error e =
      expect_refused("robot_types:\n  flat:\n    base: agilo\n    handler: {depth_m: 0}\n" +
                     match_yaml("[{number: 1, type: flat}]", "[]"));
  EXPECT_NE(e.reason.find("robot type 'flat': the handler reaches less than 1 cm"),
            std::string::npos)
      << e.reason;
}

TEST(MatchLoader, FieldSmallerThanItsGoalIsRefused) {
  const midsize::Error e =
      expect_refused("field: {preset: msl, width_m: 2.1}\nteams: [{robots: []}, {robots: []}]\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.reason.find("narrower than its goal"), std::string::npos) << e.reason;
}

TEST(MatchLoader, FieldOfViewOver360IsRefused) {
  const midsize::Error e = expect_refused(
      match_yaml("[{number: 1, type: agilo}]", "[]", "perception:\n  fov_deg: 361\n"));
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.reason.find("fov_deg' is 361"), std::string::npos) << e.reason;
}

TEST(MatchLoader, ABallErrorGrowingOverAMetrePerMetreIsRefused) {
  const midsize::Error e = expect_refused(
      match_yaml("[{number: 1, type: agilo}]", "[]", "perception:\n  ball_sigma_per_m: 1.5\n"));
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.reason.find("ball_sigma_per_m' is 1.5"), std::string::npos) << e.reason;
}

TEST(MatchLoader, TwoRobotsWithOneNumberAreRefused) {
  const midsize::Error e = expect_refused(
      "teams:\n  - name: a\n    robots:\n      - {number: 2, type: agilo}\n      - {number: 2, "
      "type: sparrow}\n  - {name: b, robots: []}\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_NE(e.reason.find("have number 2 (first at line 4)"), std::string::npos) << e.reason;
}

TEST(MatchLoader, YamlSyntaxErrorNamesFileAndLine) {
  const midsize::Error e = expect_refused("match:\n  seed: [1, 2\nfield: {}\n");
  EXPECT_GT(e.line, 0);
  EXPECT_NE(e.reason.find("YAML syntax"), std::string::npos) << e.reason;
}

TEST(MatchLoader, UnknownRobotTypeIsRefused) {
  const midsize::Error e = expect_refused(match_yaml("[{number: 1, type: hovercraft}]", "[]"));
  EXPECT_NE(e.reason.find("unknown robot type 'hovercraft'"), std::string::npos) << e.reason;
}

TEST(MatchLoader, ControlCycleMustBeAMultipleOfThePhysicsStep) {
  const midsize::Error e = expect_refused(
      match_yaml("[]", "[]", "physics: {step_s: 0.01}\ncontrol: {cycle_s: 0.055}\n"));
  EXPECT_NE(e.reason.find("whole multiple"), std::string::npos) << e.reason;
}

TEST(MatchLoader, PhysicsStepAbove10msIsRefused) {
  const midsize::Error e = expect_refused(match_yaml("[]", "[]", "physics: {step_s: 0.02}\n"));
  EXPECT_NE(e.reason.find("step_s' is 0.02"), std::string::npos) << e.reason;
}

TEST(MatchLoader, TypeFileErrorsNameTheTypeFile) {
  const auto dir = std::filesystem::temp_directory_path() / "midsize_loader_test";
  std::filesystem::create_directories(dir / "robots");
  std::filesystem::create_directories(dir / "fields");
  std::filesystem::copy_file(ms::default_config_dir() + "/fields/msl.yaml", dir / "fields/msl.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "robots/broken.yaml") << "name: broken\nbody:\n  mass_kg: 0\n";
  ms::LoadOptions opt;
  opt.config_dir = dir.string();
  const ms::LoadResult r =
      ms::load_match_string(match_yaml("[{number: 1, type: broken}]", "[]"), opt);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().file, (dir / "robots/broken.yaml").string());
  EXPECT_EQ(r.error().line, 3);
}

TEST(MatchLoader, MissingFileIsRefused) {
  const ms::LoadResult r = ms::load_match_file("/nonexistent/match.yaml");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().reason, "cannot open file: No such file or directory");  // the system's reason
  const ms::LoadResult folder = ms::load_match_file(testing::TempDir());
  ASSERT_FALSE(folder);
  EXPECT_EQ(folder.error().reason, "is a folder, not a file");
}

TEST(MatchLoader, NonFiniteNumberIsRefused) {
  const midsize::Error e = expect_refused(match_yaml("[]", "[]", "radio: {latency_s: .nan}\n"));
  EXPECT_NE(e.reason.find("must be finite"), std::string::npos) << e.reason;
}

TEST(MatchLoader, ExactlyTwoTeamsAreNeeded) {
  const midsize::Error e = expect_refused("teams: [{robots: []}]\n");
  EXPECT_NE(e.reason.find("exactly two teams"), std::string::npos) << e.reason;
}

TEST(MatchLoader, PresetAndTypeNamesCannotReachOutsideTheConfigFolder) {
  const midsize::Error e1 =
      expect_refused("field: {preset: ../../etc/passwd}\nteams: [{robots: []}, {robots: []}]\n");
  EXPECT_NE(e1.reason.find("unknown field preset"), std::string::npos) << e1.reason;
  // a name far beyond any file-name limit (found by the fuzzer: it used to throw)
  const midsize::Error e2 =
      expect_refused(match_yaml("[{number: 1, type: " + std::string(5000, 'x') + "}]", "[]"));
  EXPECT_NE(e2.reason.find("unknown robot type"), std::string::npos);
}

TEST(MatchLoader, RobotsStartingInsideEachOtherAreRefused) {
  const midsize::Error e =
      expect_refused(match_yaml("[{number: 1, type: agilo, start: [1, 1, 0]}]",
                                "[{number: 4, type: sparrow, start: [1.2, 1, 0]}]"));
  EXPECT_NE(e.reason.find("robots a 1 and b 4 start inside each other"), std::string::npos)
      << e.reason;
}

TEST(MatchLoader, RefBoxTeamIdsDefaultToMulticastGroupsAndMustBeDistinctAndNonEmpty) {
  const midsize::sim::LoadResult m =
      midsize::sim::load_match_string(match_yaml("[{number: 1, type: agilo}]", "[]", ""));
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_EQ(m->referee.refbox_team_id[0], "224.16.32.74");
  EXPECT_EQ(m->referee.refbox_team_id[1], "224.16.32.201");
  midsize::Error e = expect_refused(match_yaml(
      "[{number: 1, type: agilo}]", "[]", "referee:\n  refbox_team_ids: [\"\", \"x\"]\n"));
  EXPECT_NE(e.reason.find("must not be empty"), std::string::npos) << e.reason;
  e = expect_refused(match_yaml("[{number: 1, type: agilo}]", "[]",
                                "referee:\n  refbox_team_ids: [a, a]\n"));
  EXPECT_NE(e.reason.find("each team needs its own id"), std::string::npos) << e.reason;
}

TEST(MatchLoader, AKeyGivenTwiceIsRefusedWithBothLines) {
  const midsize::Error e = expect_refused("match:\n  seed: 1\n  name: a\n  seed: 2\n" +
                                          match_yaml("[{number: 1, type: agilo}]", "[]"));
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.reason.find("key 'seed' is given twice in one mapping (first at line 2)"), std::string::npos)
      << e.reason;
  // in a robot list's entries and in a type file alike
  const midsize::Error in_list = expect_refused(match_yaml("[{number: 1, type: agilo, number: 2}]", "[]"));
  EXPECT_NE(in_list.reason.find("key 'number' is given twice"), std::string::npos) << in_list.reason;
}

TEST(MatchLoader, ATypeNoRobotUsesIsCheckedAllTheSame) {
  const midsize::Error e = expect_refused(
      "robot_types:\n  spare:\n    base: agilo\n    drive: {max_speed_mps: -1}\n" +
      match_yaml("[{number: 1, type: agilo}]", "[]"));
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(e.reason.find("max_speed_mps' is -1"), std::string::npos) << e.reason;
}

TEST(MatchLoader, EveryRobotTypeValueHasARange) {
  // a 30 m/s robot, a 200 kg one, a 50 m/s kick, a camera that sees 100 m: each refused with its line
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"drive: {max_speed_mps: 30}", "max_speed_mps' is 30, must be > 0 and <= 10"},
      {"body: {mass_kg: 200}", "mass_kg' is 200, must be > 0 and <= 80"},
      {"kicker: {max_speed_mps: 50}", "max_speed_mps' is 50, must be >= 0 and <= 20"},
      {"camera: {range_m: 100}", "range_m' is 100, must be >= 0 and <= 50"},
      {"drive: {max_omega_radps: 100}", "max_omega_radps' is 100, must be > 0 and <= 30"},
      {"perception: {ball_sigma_m: 9}", "ball_sigma_m' is 9, must be >= 0 and <= 5"},
  };
  for (const auto& [override_text, message] : cases) {
    const midsize::Error e = expect_refused("robot_types:\n  odd:\n    base: agilo\n    " + override_text + "\n" +
                                            match_yaml("[{number: 1, type: odd}]", "[]"));
    EXPECT_EQ(e.line, 4) << override_text;
    EXPECT_NE(e.reason.find(message), std::string::npos) << override_text << ": " << e.reason;
  }
}

TEST(MatchLoader, EveryShippedRobotTypeLoads) {
  int types = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ms::default_config_dir() + "/robots")) {
    if (entry.path().extension() != ".yaml") continue;
    ++types;
    const std::string name = entry.path().stem().string();
    const ms::LoadResult r = ms::load_match_string(match_yaml("[{number: 1, type: " + name + "}]", "[]"));
    EXPECT_TRUE(r) << name << ": " << r.error().message();
  }
  EXPECT_GE(types, 2);
}

TEST(MatchLoader, ANumberTheRunningCamerasCannotEncodeIsRefusedWithItsLine) {
  const std::string teams = match_yaml("[{number: 16, type: agilo}]", "[{number: 1, type: sparrow}]");
  // the cameras run in this match: refused at load, at the number's line
  const midsize::Error e = expect_refused("groundtruth: {live: true}\n" + teams);
  EXPECT_NE(e.reason.find("player 16"), std::string::npos) << e.reason;
  EXPECT_NE(e.reason.find("encodes numbers 1 to 15"), std::string::npos) << e.reason;
  EXPECT_GT(e.line, 1);
  // a sync match that does not run them may use any number up to 99
  EXPECT_TRUE(ms::load_match_string(teams));
}

TEST(Format, NumbersReadAsPeopleWriteThem) {
  EXPECT_EQ(ms::format_number(245.0), "245");
  EXPECT_EQ(ms::format_number(0.5), "0.5");
  EXPECT_EQ(ms::format_number(1.25), "1.25");
  EXPECT_EQ(ms::format_number(2.0 / 3.0), "0.667");
  EXPECT_EQ(ms::format_number(-0.0001), "0");
  EXPECT_EQ(ms::format_number(-3.0), "-3");
}
