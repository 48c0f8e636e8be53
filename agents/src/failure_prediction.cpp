#include "midsize/agents/failure_prediction.hpp"

#include <algorithm>

namespace midsize::agents {

namespace {

std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// the candidates by predicted time, the smaller number first among equals
std::vector<Candidate> ranked(std::vector<Candidate> times) {
  std::stable_sort(times.begin(), times.end(), [](const Candidate& a, const Candidate& b) {
    return a.time_s < b.time_s || (a.time_s == b.time_s && a.number < b.number);
  });
  return times;
}

}  // namespace

const std::vector<std::string>& FailurePredictor::feature_names() {
  static const std::vector<std::string> names = {"gap_s", "best_s", "third_gap_s", "own_rank"};
  return names;
}

const std::vector<std::string>& FailurePredictor::class_names() {
  static const std::vector<std::string> names = {"Fail", "Success"};
  return names;
}

std::vector<double> FailurePredictor::features(const std::vector<Candidate>& times, std::uint32_t observer) {
  const std::vector<Candidate> r = ranked(times);
  auto at = [&](std::size_t i) { return std::min(r[i].time_s, kCapS); };
  const double best = r.empty() ? kCapS : at(0);
  // the gap to the i-th best; nobody there: as wide as it can be
  auto gap = [&](std::size_t i) { return i < r.size() ? std::min(at(i) - best, kCapS) : kCapS; };
  double rank = static_cast<double>(r.size());  // not among them: after the last
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i].number == observer) rank = static_cast<double>(i);
  return {gap(1), best, gap(2), rank};
}

Result<FailurePredictor> FailurePredictor::of(models::DecisionTree tree, const std::string& file) {
  if (tree.features() != feature_names())
    return Error{"not a coordination-failure tree: its features are (" + listed(tree.features()) + "), expected (" +
                     listed(feature_names()) + ")",
                 file};
  if (tree.classes() != class_names())
    return Error{"not a coordination-failure tree: its classes are (" + listed(tree.classes()) + "), expected (" +
                     listed(class_names()) + ")",
                 file};
  return FailurePredictor(std::move(tree));
}

Result<FailurePredictor> FailurePredictor::from_file(const std::string& path) {
  auto text = models::read_text_file(path);
  if (!text) return text.error();
  auto tree = models::DecisionTree::from_json(*text, path);
  if (!tree) return tree.error();
  return of(std::move(*tree), path);
}

bool FailurePredictor::predicts_failure(const std::vector<Candidate>& times, std::uint32_t observer) const {
  if (times.size() < 2) return false;
  const std::vector<double> x = features(times, observer);
  return tree_.predict(x) == 0;
}

std::uint32_t FailurePredictor::locker_room_choice(const std::vector<Candidate>& times) {
  const std::vector<Candidate> r = ranked(times);
  if (r.empty()) return 0;
  if (r.size() == 1) return r[0].number;
  return std::max(r[0].number, r[1].number);
}

}  // namespace midsize::agents
