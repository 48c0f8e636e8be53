#include "midsize/models/decision_tree.hpp"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>

#include "detail/json_errors.hpp"
#include "detail/tree_links.hpp"
#include "detail/text.hpp"

namespace midsize::models {
namespace {

using nlohmann::json;

// WEKA's Utils comparisons: within 1e-6
bool eq(double a, double b) { return a - b < 1e-6 && b - a < 1e-6; }
bool gr(double a, double b) { return a - b > 1e-6; }
bool sm_or_eq(double a, double b) { return a - b < 1e-6; }
double ln_func(double x) { return x < 1e-6 ? 0.0 : x * std::log(x); }
const double kLog2 = std::log(2.0);

double total(const std::vector<double>& w) { return std::accumulate(w.begin(), w.end(), 0.0); }
int max_class(const std::vector<double>& w) {
  int best = 0;
  for (std::size_t c = 1; c < w.size(); ++c)
    if (gr(w[c], w[static_cast<std::size_t>(best)])) best = static_cast<int>(c);
  return best;
}
double incorrect(const std::vector<double>& w) { return total(w) - w[static_cast<std::size_t>(max_class(w))]; }

// entropies times the weight, in bits (WEKA's EntropyBasedSplitCrit)
double old_entropy(const std::vector<double>& per_class) {
  double sum = 0;
  for (double w : per_class) sum += ln_func(w);
  return (ln_func(total(per_class)) - sum) / kLog2;
}
double new_entropy(const std::vector<double> bags[2]) {
  double sum = 0;
  for (int b = 0; b < 2; ++b) {
    for (double w : bags[b]) sum += ln_func(w);
    sum -= ln_func(total(bags[b]));
  }
  return -sum / kLog2;
}
double split_entropy(const std::vector<double> bags[2], double all) {
  double sum = 0;
  const double known = total(bags[0]) + total(bags[1]);
  if (gr(known, 0)) {
    for (int b = 0; b < 2; ++b) sum -= ln_func(total(bags[b]));
    sum -= ln_func(all - known);
    sum += ln_func(all);
  }
  return sum / kLog2;
}

struct Growing {
  std::vector<std::size_t> rows;
  std::vector<double> weights;  // per class
  bool leaf = true;
  bool empty = false;
  int feature = -1;
  double threshold = 0;
  std::unique_ptr<Growing> son[2];
};

struct Candidate {
  bool valid = false;
  double info_gain = 0, gain_ratio = 0, threshold = 0;
  int feature = -1;
};

class Grower {
 public:
  Grower(const Dataset& data, std::vector<double> weights, const DecisionTreeOptions& options)
      : data_(data), w_(std::move(weights)), options_(options) {}

  std::vector<double> class_weights(const std::vector<std::size_t>& rows) const {
    std::vector<double> out(data_.classes.size(), 0.0);
    for (std::size_t i : rows) out[static_cast<std::size_t>(data_.y[i])] += w_[i];
    return out;
  }

  void build(Growing& node, const std::vector<std::size_t>& all_rows) {
    node.weights = class_weights(node.rows);
    const Candidate best = select(node, all_rows);
    if (!best.valid) {
      node.leaf = true;
      node.empty = eq(total(node.weights), 0);
      return;
    }
    node.leaf = false;
    node.feature = best.feature;
    node.threshold = best.threshold;
    for (auto& s : node.son) s = std::make_unique<Growing>();
    split_rows(node, node.rows, node.son[0]->rows, node.son[1]->rows);
    for (auto& s : node.son) build(*s, all_rows);
  }

  double training_errors(const Growing& node) const {
    if (node.leaf) return incorrect(node.weights);
    return training_errors(*node.son[0]) + training_errors(*node.son[1]);
  }

  void collapse(Growing& node) {
    if (node.leaf) return;
    if (training_errors(node) >= incorrect(node.weights) - 1e-3) {
      make_leaf(node);
      return;
    }
    for (auto& s : node.son) collapse(*s);
  }

  void prune(Growing& node) {
    if (node.leaf) return;
    for (auto& s : node.son) prune(*s);
    const int largest = gr(total(node.son[1]->weights), total(node.son[0]->weights)) ? 1 : 0;
    const double errors_largest = options_.subtree_raising
                                      ? errors_for_branch(*node.son[largest], node.rows)
                                      : 1e300;
    const double errors_leaf = errors_for(node.weights);
    const double errors_tree = estimated_errors(node);
    if (sm_or_eq(errors_leaf, errors_tree + 0.1) && sm_or_eq(errors_leaf, errors_largest + 0.1)) {
      make_leaf(node);
      return;
    }
    if (sm_or_eq(errors_largest, errors_tree + 0.1)) {
      // subtree raising: the largest branch takes this node's place and all its examples
      std::unique_ptr<Growing> raised = std::move(node.son[largest]);
      std::vector<std::size_t> rows = std::move(node.rows);
      node.leaf = raised->leaf;
      node.feature = raised->feature;
      node.threshold = raised->threshold;
      node.son[0] = std::move(raised->son[0]);
      node.son[1] = std::move(raised->son[1]);
      redistribute(node, std::move(rows));
      prune(node);
    }
  }

 private:
  void make_leaf(Growing& node) {
    node.leaf = true;
    node.son[0].reset();
    node.son[1].reset();
  }

  void split_rows(const Growing& node, const std::vector<std::size_t>& rows,
                  std::vector<std::size_t>& left, std::vector<std::size_t>& right) const {
    for (std::size_t i : rows)
      (data_.at(i, static_cast<std::size_t>(node.feature)) <= node.threshold ? left : right).push_back(i);
  }

  void redistribute(Growing& node, std::vector<std::size_t> rows) {
    node.rows = std::move(rows);
    node.weights = class_weights(node.rows);
    if (node.leaf) {
      if (!eq(total(node.weights), 0)) node.empty = false;
      return;
    }
    std::vector<std::size_t> left, right;
    split_rows(node, node.rows, left, right);
    redistribute(*node.son[0], std::move(left));
    redistribute(*node.son[1], std::move(right));
  }

  double errors_for(const std::vector<double>& weights) const {
    const double n = total(weights);
    if (eq(n, 0)) return 0;
    const double e = incorrect(weights);
    return e + added_errors(n, e, options_.confidence);
  }
  double estimated_errors(const Growing& node) const {
    if (node.leaf) return errors_for(node.weights);
    return estimated_errors(*node.son[0]) + estimated_errors(*node.son[1]);
  }
  double errors_for_branch(const Growing& node, const std::vector<std::size_t>& rows) const {
    if (node.leaf) return errors_for(class_weights(rows));
    std::vector<std::size_t> left, right;
    split_rows(node, rows, left, right);
    return errors_for_branch(*node.son[0], left) + errors_for_branch(*node.son[1], right);
  }

  // WEKA's C45ModelSelection.selectModel
  Candidate select(const Growing& node, const std::vector<std::size_t>& all_rows) const {
    const double weight = total(node.weights);
    if (weight < 2 * options_.min_per_leaf - 1e-6 ||
        eq(weight, node.weights[static_cast<std::size_t>(max_class(node.weights))]))
      return {};
    std::vector<Candidate> candidates;
    double average_gain = 0;
    int valid = 0;
    for (int f = 0; f < static_cast<int>(data_.dimensions()); ++f) {
      Candidate c = numeric_split(node, f, weight);
      if (c.valid) {
        average_gain += c.info_gain;
        ++valid;
      }
      candidates.push_back(c);
    }
    if (valid == 0) return {};
    average_gain /= valid;
    Candidate best;
    double best_ratio = 0;
    for (const Candidate& c : candidates) {
      if (c.valid && c.info_gain >= average_gain - 1e-3 && gr(c.gain_ratio, best_ratio)) {
        best = c;
        best_ratio = c.gain_ratio;
      }
    }
    if (eq(best_ratio, 0)) return {};
    // the threshold becomes the largest training value not above it (C4.5's choice)
    double moved = -1e308;
    for (std::size_t i : all_rows) {
      const double v = data_.at(i, static_cast<std::size_t>(best.feature));
      if (gr(v, moved) && sm_or_eq(v, best.threshold)) moved = v;
    }
    best.threshold = moved;
    return best;
  }

  // WEKA's C45Split.handleNumericAttribute
  Candidate numeric_split(const Growing& node, int feature, double weight) const {
    Candidate out;
    const auto f = static_cast<std::size_t>(feature);
    std::vector<std::size_t> sorted = node.rows;
    std::stable_sort(sorted.begin(), sorted.end(),
                     [&](std::size_t a, std::size_t b) { return data_.at(a, f) < data_.at(b, f); });
    const std::size_t classes = data_.classes.size();
    std::vector<double> bags[2] = {std::vector<double>(classes, 0.0), node.weights};
    double min_split = 0.1 * weight / static_cast<double>(classes);
    if (sm_or_eq(min_split, options_.min_per_leaf)) min_split = options_.min_per_leaf;
    else if (gr(min_split, 25)) min_split = 25;
    if (static_cast<double>(sorted.size()) < 2 * min_split - 1e-6) return out;
    const double default_entropy = old_entropy(node.weights);
    std::size_t last = 0;
    int split_index = -1, candidates = 0;
    double best_gain = 0;
    for (std::size_t next = 1; next < sorted.size(); ++next) {
      if (data_.at(sorted[next - 1], f) + 1e-5 < data_.at(sorted[next], f)) {
        for (std::size_t k = last; k < next; ++k) {
          const auto c = static_cast<std::size_t>(data_.y[sorted[k]]);
          bags[0][c] += w_[sorted[k]];
          bags[1][c] -= w_[sorted[k]];
        }
        if (total(bags[0]) >= min_split - 1e-6 && total(bags[1]) >= min_split - 1e-6) {
          const double gain = info_gain(bags, weight, default_entropy);
          if (gr(gain, best_gain)) {
            best_gain = gain;
            split_index = static_cast<int>(next) - 1;
          }
          ++candidates;
        }
        last = next;
      }
    }
    if (candidates == 0) return out;
    if (options_.mdl_correction) best_gain -= std::log2(static_cast<double>(candidates)) / weight;
    if (sm_or_eq(best_gain, 0)) return out;
    const auto s = static_cast<std::size_t>(split_index);
    const double lo = data_.at(sorted[s], f), hi = data_.at(sorted[s + 1], f);
    out.threshold = (lo + hi) / 2;
    if (out.threshold == hi) out.threshold = lo;
    std::vector<double> best_bags[2] = {std::vector<double>(classes, 0.0),
                                        std::vector<double>(classes, 0.0)};
    for (std::size_t k = 0; k < sorted.size(); ++k)
      best_bags[k <= s ? 0 : 1][static_cast<std::size_t>(data_.y[sorted[k]])] += w_[sorted[k]];
    out.valid = true;
    out.feature = feature;
    out.info_gain = best_gain;
    const double split_info = split_entropy(best_bags, weight);
    out.gain_ratio = eq(split_info, 0) ? 0 : best_gain / (split_info / weight);
    return out;
  }

  static double info_gain(const std::vector<double> bags[2], double all, double old) {
    const double numerator = old - new_entropy(bags);
    if (eq(numerator, 0)) return 0;
    const double known = total(bags[0]) + total(bags[1]);
    return numerator * (1 - (all - known) / all) / known;
  }

  const Dataset& data_;
  std::vector<double> w_;
  DecisionTreeOptions options_;
};

void flatten(const Growing& g, int parent_class, std::vector<DecisionTree::Node>& out) {
  const std::size_t at = out.size();
  out.emplace_back();
  out[at].weights = g.weights;
  // an empty leaf predicts what its parent would (WEKA: the parent's distribution)
  out[at].predicted = eq(total(g.weights), 0) ? parent_class : max_class(g.weights);
  if (g.leaf) return;
  out[at].feature = g.feature;
  out[at].threshold = g.threshold;
  const int mine = out[at].predicted;
  out[at].left = static_cast<int>(out.size());
  flatten(*g.son[0], mine, out);
  out[at].right = static_cast<int>(out.size());
  flatten(*g.son[1], mine, out);
}

}  // namespace

double added_errors(double n, double e, double cf) {
  if (cf > 0.5) return 0;
  if (e < 1) {
    // the exact binomial bound at e = 0, interpolated to e = 1 as C4.5 does
    const double base = n * (1 - std::pow(cf, 1 / n));
    if (e == 0) return base;
    return base + e * (added_errors(n, 1, cf) - base);
  }
  if (e + 0.5 >= n) return std::max(n - e, 0.0);
  const double z = boost::math::quantile(boost::math::normal(), 1 - cf);
  const double f = (e + 0.5) / n;
  const double r =
      (f + z * z / (2 * n) + z * std::sqrt(f / n - f * f / n + z * z / (4 * n * n))) / (1 + z * z / n);
  return r * n - e;
}

DecisionTree DecisionTree::train(const Dataset& data, const DecisionTreeOptions& options) {
  MIDSIZE_ASSERT(data.size() > 0 && data.nominal());
  const std::size_t classes = data.classes.size();
  std::vector<double> weights(data.size(), 1.0);
  if (!options.costs.empty()) {
    MIDSIZE_ASSERT(options.costs.size() == classes);
    std::vector<double> per_class(classes, 0.0);
    for (double y : data.y) per_class[static_cast<std::size_t>(y)] += 1;
    std::vector<double> factor(classes, 0.0);
    double sum_factors = 0;
    for (std::size_t c = 0; c < classes; ++c) {
      if (eq(per_class[c], 0)) continue;
      const double row = std::accumulate(options.costs[c].begin(), options.costs[c].end(), 0.0);
      factor[c] = row * static_cast<double>(data.size());
      sum_factors += row * per_class[c];
    }
    for (std::size_t i = 0; i < data.size(); ++i)
      weights[i] = factor[static_cast<std::size_t>(data.y[i])] / sum_factors;
  }
  Grower grower(data, std::move(weights), options);
  Growing root;
  root.rows.resize(data.size());
  std::iota(root.rows.begin(), root.rows.end(), std::size_t{0});
  const std::vector<std::size_t> all = root.rows;
  grower.build(root, all);
  if (options.collapse) grower.collapse(root);
  if (options.prune) grower.prune(root);
  DecisionTree tree;
  tree.features_ = data.features;
  tree.classes_ = data.classes;
  tree.target_ = data.target;
  flatten(root, 0, tree.nodes_);
  return tree;
}

int DecisionTree::predict(std::span<const double> x) const {
  std::size_t at = 0;
  while (nodes_[at].feature >= 0)
    at = static_cast<std::size_t>(x[static_cast<std::size_t>(nodes_[at].feature)] <= nodes_[at].threshold
                                      ? nodes_[at].left
                                      : nodes_[at].right);
  return nodes_[at].predicted;
}

double DecisionTree::accuracy(const Dataset& data) const {
  std::size_t right = 0;
  for (std::size_t i = 0; i < data.size(); ++i)
    right += predict(data.row(i)) == static_cast<int>(data.y[i]);
  return data.size() ? static_cast<double>(right) / static_cast<double>(data.size()) : 0.0;
}

std::vector<std::vector<std::size_t>> DecisionTree::confusion(const Dataset& data) const {
  std::vector<std::vector<std::size_t>> out(classes_.size(), std::vector<std::size_t>(classes_.size(), 0));
  for (std::size_t i = 0; i < data.size(); ++i)
    ++out[static_cast<std::size_t>(data.y[i])][static_cast<std::size_t>(predict(data.row(i)))];
  return out;
}

std::size_t DecisionTree::leaves() const {
  return static_cast<std::size_t>(
      std::count_if(nodes_.begin(), nodes_.end(), [](const Node& n) { return n.feature < 0; }));
}

std::string DecisionTree::to_weka_string() const {
  std::string out;
  auto leaf_text = [&](const Node& n) {
    const double all = total(n.weights);
    const double wrong = all - n.weights[static_cast<std::size_t>(n.predicted)];
    std::string s = classes_[static_cast<std::size_t>(n.predicted)] + " (" + detail::fixed(all, 1);
    if (wrong > 0) s += "/" + detail::fixed(wrong, 1);
    return s + ")";
  };
  auto walk = [&](auto&& self, std::size_t at, int level) -> void {
    const Node& n = nodes_[at];
    for (int side = 0; side < 2; ++side) {
      const Node& child = nodes_[static_cast<std::size_t>(side ? n.right : n.left)];
      out += "\n";
      for (int l = 0; l < level; ++l) out += "|   ";
      out += features_[static_cast<std::size_t>(n.feature)] + (side ? " > " : " <= ") +
             detail::format_number(n.threshold);
      if (child.feature < 0) out += ": " + leaf_text(child);
      else self(self, static_cast<std::size_t>(side ? n.right : n.left), level + 1);
    }
  };
  if (nodes_[0].feature < 0) out += ": " + leaf_text(nodes_[0]);
  else walk(walk, 0, 0);
  out += "\n\nNumber of Leaves  : \t" + std::to_string(leaves()) + "\n\nSize of the tree : \t" +
         std::to_string(nodes_.size()) + "\n";
  return out;
}

std::string DecisionTree::to_json() const {
  json nodes = json::array();
  for (const Node& n : nodes_) {
    json j = {{"weights", n.weights}, {"predicted", n.predicted}};
    if (n.feature >= 0) {
      j["feature"] = n.feature;
      j["threshold"] = n.threshold;
      j["left"] = n.left;
      j["right"] = n.right;
    }
    nodes.push_back(std::move(j));
  }
  json doc = {{"format", "midsize-decision-tree"}, {"version", 1}, {"features", features_},
              {"target", target_}, {"classes", classes_}, {"nodes", std::move(nodes)}};
  return doc.dump() + "\n";
}

Result<DecisionTree> DecisionTree::from_json(std::string_view text, const std::string& file) {
  auto parsed = detail::parse_json(text, file);
  if (!parsed) return parsed.error();
  detail::JsonReader r(file);
  DecisionTree tree;
  if (!r.expect_format(*parsed, "midsize-decision-tree", 1) ||
      !r.string_list(*parsed, "features", tree.features_) ||
      !r.string_field(*parsed, "target", tree.target_) ||
      !r.string_list(*parsed, "classes", tree.classes_))
    return r.error();
  if (tree.classes_.size() < 2) return Error{"\"classes\": fewer than two classes", file};
  if (tree.features_.empty()) return Error{"\"features\": the tree has no features", file};
  const json* nodes = r.field(*parsed, "nodes", json::value_t::array);
  if (!nodes) return r.error();
  if (nodes->empty()) return Error{"\"nodes\": the tree has no nodes", file};
  detail::TreeLinks links(nodes->size(), tree.features_.size(), file);
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    const json& j = (*nodes)[i];
    const std::string where = "nodes[" + std::to_string(i) + "]";
    Node n;
    long long predicted = 0;
    if (!r.numbers(j, "weights", n.weights, where) || !r.integer(j, "predicted", predicted, where))
      return r.error();
    if (n.weights.size() != tree.classes_.size())
      return Error{where + ".weights: " + std::to_string(n.weights.size()) + " weights for " +
                       std::to_string(tree.classes_.size()) + " classes",
                   file};
    if (predicted < 0 || predicted >= static_cast<long long>(tree.classes_.size()))
      return Error{where + ".predicted: " + std::to_string(predicted) + " is not a class index", file};
    n.predicted = static_cast<int>(predicted);
    detail::SplitLinks split;
    if (auto bad = links.read(j, i, r, split)) return *bad;
    n.feature = split.feature;
    n.threshold = split.threshold;
    n.left = split.left;
    n.right = split.right;
    tree.nodes_.push_back(std::move(n));
  }
  if (auto bad = links.orphan()) return *bad;
  return tree;
}

}  // namespace midsize::models
