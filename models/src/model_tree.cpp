#include "midsize/models/model_tree.hpp"

#include <algorithm>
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

// WEKA's Utils.eq: equal within 1e-6
bool nearly_equal(double a, double b) { return a - b < 1e-6 && b - a < 1e-6; }

double population_sd(const Dataset& data, std::span<const std::size_t> rows) {
  if (rows.size() < 2) return 0;
  double sum = 0, squares = 0;
  for (std::size_t i : rows) {
    sum += data.y[i];
    squares += data.y[i] * data.y[i];
  }
  const double n = static_cast<double>(rows.size());
  return std::sqrt(std::abs((squares - sum * sum / n) / n));
}

// the tree while it is grown and pruned: each node keeps its examples
struct Growing {
  std::vector<std::size_t> rows;
  bool leaf = true;
  int feature = -1;
  double threshold = 0;
  std::unique_ptr<Growing> left, right;
  Growing* parent = nullptr;
  std::vector<int> model_features;  // the attributes tested in its subtree
  LinearModel model;
  int parameters = 1;  // of the chosen model (linear or subtree), the constant counted
  double rms = 0;
};

struct Split {
  int feature = -1;
  double threshold = 0;
  double impurity = -1e20;
};

class Grower {
 public:
  Grower(const Dataset& data, const ModelTreeOptions& options)
      : data_(data), options_(options) {
    std::vector<std::size_t> all(data.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    global_sd_ = population_sd(data, all);
  }
  double global_sd() const { return global_sd_; }

  void grow(Growing& node) {
    node.leaf = static_cast<int>(node.rows.size()) < options_.min_examples ||
                population_sd(data_, node.rows) < global_sd_ * options_.min_deviation_fraction;
    if (!node.leaf) {
      Split best;
      for (int f = 0; f < static_cast<int>(data_.dimensions()); ++f) {
        const Split s = best_split_on(node.rows, f);
        if (std::abs(s.impurity - best.impurity) > 1e-6 && s.impurity > best.impurity + 1e-6)
          best = s;
      }
      if (best.feature < 0) {
        node.leaf = true;
      } else {
        node.feature = best.feature;
        node.threshold = best.threshold;
        node.left = std::make_unique<Growing>();
        node.right = std::make_unique<Growing>();
        node.left->parent = node.right->parent = &node;
        for (std::size_t i : node.rows)
          (data_.at(i, static_cast<std::size_t>(best.feature)) <= best.threshold ? node.left
                                                                                  : node.right)
              ->rows.push_back(i);
        MIDSIZE_ASSERT(!node.left->rows.empty() && !node.right->rows.empty());
        grow(*node.left);
        grow(*node.right);
        if (!options_.constant_leaves) {
          std::vector<bool> tested(data_.dimensions(), false);
          tested_below(node, tested);
          for (std::size_t f = 0; f < tested.size(); ++f)
            if (tested[f]) node.model_features.push_back(static_cast<int>(f));
        }
      }
    }
    if (node.leaf) {
      node.model_features.clear();
      node.parameters = 1;
    }
  }

  // WEKA's prune(): bottom-up, the node's linear model against its subtree by adjusted error
  void prune(Growing& node) {
    node.model = fit_linear(data_, node.rows, node.model_features);
    const double rms_model = rms(node.rows, [&](std::size_t i) { return node.model.predict(data_.row(i)); });
    if (node.leaf) {
      node.rms = rms_model;
      return;
    }
    prune(*node.left);
    prune(*node.right);
    const double n = static_cast<double>(node.rows.size());
    const double adjusted_model = rms_model * pruning_factor(n, node.model.parameters() + 1);
    const double rms_subtree =
        rms(node.rows, [&](std::size_t i) { return predict(node, data_.row(i)); });
    const int subtree_parameters = node.left->parameters + node.right->parameters + 1;
    const double adjusted_subtree = rms_subtree * pruning_factor(n, subtree_parameters);
    if (adjusted_model <= adjusted_subtree || adjusted_model < global_sd_ * 1e-5) {
      node.leaf = true;
      node.left.reset();
      node.right.reset();
      node.parameters = node.model.parameters() + 1;
      node.rms = rms_model;
    } else {
      node.parameters = subtree_parameters;
      node.rms = rms_subtree;
    }
  }

  // without pruning: every node's linear model as grown
  void install(Growing& node) {
    if (!node.leaf) {
      install(*node.left);
      install(*node.right);
    }
    node.model = fit_linear(data_, node.rows, node.model_features);
    node.rms = rms(node.rows, [&](std::size_t i) { return node.model.predict(data_.row(i)); });
  }

  // M5 smoothing folded into each leaf: every ancestor's model mixed in by (n·p + k·q)/(n + k)
  void smooth(Growing& node) {
    if (node.leaf) {
      LinearModel m = node.model;
      const double k = options_.smoothing_k;
      for (const Growing* current = &node; current->parent; current = current->parent) {
        const double n = static_cast<double>(current->rows.size());
        const LinearModel& above = current->parent->model;
        for (std::size_t j = 0; j < m.coefficients.size(); ++j)
          m.coefficients[j] = (m.coefficients[j] * n + k * above.coefficients[j]) / (n + k);
        m.intercept = (m.intercept * n + k * above.intercept) / (n + k);
      }
      smoothed_.emplace_back(&node, std::move(m));
      return;
    }
    smooth(*node.left);
    smooth(*node.right);
  }
  void apply_smoothing() {
    for (auto& [node, model] : smoothed_) node->model = std::move(model);
  }

 private:
  // WEKA's YongSplitInfo on one attribute: candidates between distinct
  // sorted values, each side at least a fifth of the node
  Split best_split_on(const std::vector<std::size_t>& rows, int feature) const {
    Split best;
    const std::size_t n = rows.size();
    if (n < 4) return best;
    const auto f = static_cast<std::size_t>(feature);
    std::vector<std::size_t> sorted = rows;
    std::stable_sort(sorted.begin(), sorted.end(), [&](std::size_t a, std::size_t b) {
      return data_.at(a, f) < data_.at(b, f);
    });
    const std::size_t len = n < 5 ? 1 : n / 5;
    double sum = 0, squares = 0;
    for (std::size_t i : sorted) {
      sum += data_.y[i];
      squares += data_.y[i] * data_.y[i];
    }
    const double total = static_cast<double>(n);
    const double va = std::abs((total * squares - sum * sum) / (total * total));
    const double root_all = std::pow(va, 0.2);
    double nl = 0, sl = 0, s2l = 0;
    for (std::size_t i = 0; i < len; ++i) {
      nl += 1;
      sl += data_.y[sorted[i]];
      s2l += data_.y[sorted[i]] * data_.y[sorted[i]];
    }
    for (std::size_t i = len; i + len + 1 <= n - 1; ++i) {
      const double yi = data_.y[sorted[i]];
      nl += 1;
      sl += yi;
      s2l += yi * yi;
      const double value = data_.at(sorted[i], f), next = data_.at(sorted[i + 1], f);
      if (nearly_equal(next, value)) continue;
      const double nr = total - nl, sr = sum - sl, s2r = squares - s2l;
      const double vl = std::abs((nl * s2l - sl * sl) / (nl * nl));
      const double vr = std::abs((nr * s2r - sr * sr) / (nr * nr));
      const double impurity =
          root_all - nl / total * std::pow(vl, 0.2) - nr / total * std::pow(vr, 0.2);
      if (impurity > best.impurity) {
        best.impurity = impurity;
        best.feature = feature;
        best.threshold = (value + next) * 0.5;
      }
    }
    return best;
  }

  static void tested_below(const Growing& node, std::vector<bool>& tested) {
    if (node.leaf) return;
    tested[static_cast<std::size_t>(node.feature)] = true;
    tested_below(*node.left, tested);
    tested_below(*node.right, tested);
  }

  double predict(const Growing& node, std::span<const double> x) const {
    const Growing* at = &node;
    while (!at->leaf) at = x[static_cast<std::size_t>(at->feature)] <= at->threshold ? at->left.get() : at->right.get();
    return at->model.predict(x);
  }

  template <typename Predict>
  double rms(const std::vector<std::size_t>& rows, Predict predict_row) const {
    double se = 0;
    for (std::size_t i : rows) {
      const double e = predict_row(i) - data_.y[i];
      se += e * e;
    }
    return std::sqrt(se / static_cast<double>(rows.size()));
  }

  double pruning_factor(double n, int parameters) const {
    const double v = parameters;
    if (n <= v) return 10.0;
    return (n + options_.pruning_multiplier * v) / (n - v);
  }

  const Dataset& data_;
  ModelTreeOptions options_;
  double global_sd_ = 0;
  std::vector<std::pair<Growing*, LinearModel>> smoothed_;
};

void flatten(const Growing& g, std::vector<ModelTree::Node>& out) {
  const std::size_t at = out.size();
  out.emplace_back();
  out[at].examples = g.rows.size();
  out[at].model = g.model;
  out[at].rms = g.rms;
  if (g.leaf) return;
  out[at].feature = g.feature;
  out[at].threshold = g.threshold;
  out[at].left = static_cast<int>(out.size());
  flatten(*g.left, out);
  out[at].right = static_cast<int>(out.size());
  flatten(*g.right, out);
}

}  // namespace

ModelTree ModelTree::train(const Dataset& data, const ModelTreeOptions& options) {
  MIDSIZE_ASSERT(data.size() > 0 && !data.nominal());
  Grower grower(data, options);
  Growing root;
  root.rows.resize(data.size());
  std::iota(root.rows.begin(), root.rows.end(), std::size_t{0});
  grower.grow(root);
  if (options.prune) grower.prune(root);
  else grower.install(root);
  if (options.smooth) {
    grower.smooth(root);
    grower.apply_smoothing();
  }
  ModelTree tree;
  tree.features_ = data.features;
  tree.target_ = data.target;
  flatten(root, tree.nodes_);
  return tree;
}

std::size_t ModelTree::rule_for(std::span<const double> x) const {
  std::size_t leaf_number = 0;
  // leaves are numbered left to right, as rules() lists them
  std::vector<std::size_t> leaf_index(nodes_.size(), 0);
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].feature < 0) leaf_index[i] = leaf_number++;
  std::size_t at = 0;
  while (nodes_[at].feature >= 0)
    at = static_cast<std::size_t>(x[static_cast<std::size_t>(nodes_[at].feature)] <= nodes_[at].threshold
                                      ? nodes_[at].left
                                      : nodes_[at].right);
  return leaf_index[at];
}

double ModelTree::predict(std::span<const double> x) const {
  std::size_t at = 0;
  while (nodes_[at].feature >= 0)
    at = static_cast<std::size_t>(x[static_cast<std::size_t>(nodes_[at].feature)] <= nodes_[at].threshold
                                      ? nodes_[at].left
                                      : nodes_[at].right);
  return nodes_[at].model.predict(x);
}

double ModelTree::mae(const Dataset& data) const {
  double sum = 0;
  for (std::size_t i = 0; i < data.size(); ++i) sum += std::abs(predict(data.row(i)) - data.y[i]);
  return data.size() ? sum / static_cast<double>(data.size()) : 0.0;
}

double ModelTree::rmse(const Dataset& data) const {
  double sum = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const double e = predict(data.row(i)) - data.y[i];
    sum += e * e;
  }
  return data.size() ? std::sqrt(sum / static_cast<double>(data.size())) : 0.0;
}

std::size_t ModelTree::leaves() const {
  return static_cast<std::size_t>(
      std::count_if(nodes_.begin(), nodes_.end(), [](const Node& n) { return n.feature < 0; }));
}

std::vector<Rule> ModelTree::rules() const {
  std::vector<Rule> out;
  std::vector<Condition> path;
  auto walk = [&](auto&& self, std::size_t at) -> void {
    const Node& n = nodes_[at];
    if (n.feature < 0) {
      out.push_back({path, n.model, n.examples});
      return;
    }
    path.push_back({n.feature, false, n.threshold});
    self(self, static_cast<std::size_t>(n.left));
    path.back().greater = true;
    self(self, static_cast<std::size_t>(n.right));
    path.pop_back();
  };
  if (!nodes_.empty()) walk(walk, 0);
  return out;
}

std::string format_linear_model(const LinearModel& model, const std::vector<std::string>& features,
                                int decimals) {
  std::string out;
  for (std::size_t j = 0; j < model.coefficients.size(); ++j) {
    const double c = model.coefficients[j];
    if (c == 0.0) continue;
    if (out.empty()) out += detail::fixed(c, decimals);
    else out += (c < 0 ? " - " : " + ") + detail::fixed(std::abs(c), decimals);
    out += "*" + features[j];
  }
  const double b = model.intercept;
  if (out.empty()) return detail::fixed(b, decimals);
  return out + (b < 0 ? " - " : " + ") + detail::fixed(std::abs(b), decimals);
}

std::string ModelTree::to_rules_string(int decimals) const {
  std::string out;
  const std::vector<Rule> all = rules();
  for (std::size_t r = 0; r < all.size(); ++r) {
    out += "R" + std::to_string(r + 1) + ": ";
    for (std::size_t c = 0; c < all[r].conditions.size(); ++c) {
      const Condition& k = all[r].conditions[c];
      if (c) out += " & ";
      out += "(" + features_[static_cast<std::size_t>(k.feature)] + (k.greater ? " > " : " <= ") +
             detail::fixed(k.threshold, decimals) + ")";
    }
    if (all[r].conditions.empty()) out += "(true)";
    out += " : " + format_linear_model(all[r].model, features_, decimals) + "\n";
  }
  return out;
}

std::string ModelTree::to_weka_string() const {
  std::string out;
  std::vector<std::size_t> leaf_number(nodes_.size(), 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].feature < 0) leaf_number[i] = ++count;
  auto walk = [&](auto&& self, std::size_t at, int level) -> void {
    const Node& n = nodes_[at];
    if (n.feature < 0) {
      out += "LM" + std::to_string(leaf_number[at]) + " (" + std::to_string(n.examples) + ")\n";
      return;
    }
    for (int side = 0; side < 2; ++side) {
      out += "\n";
      for (int l = 0; l < level; ++l) out += "|   ";
      out += features_[static_cast<std::size_t>(n.feature)] + (side ? " >  " : " <= ") +
             detail::fixed(n.threshold, 3) + " : ";
      self(self, static_cast<std::size_t>(side ? n.right : n.left), level + 1);
    }
  };
  if (nodes_.size() == 1) out += "LM1 (" + std::to_string(nodes_[0].examples) + ")\n";
  else walk(walk, 0, 0);
  out += "\n";
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].feature >= 0) continue;
    out += "LM num: " + std::to_string(leaf_number[i]) + "\n" + target_ + " = " +
           format_linear_model(nodes_[i].model, features_, 4) + "\n\n";
  }
  out += "Number of Rules : " + std::to_string(count) + "\n";
  return out;
}

std::string ModelTree::to_json() const {
  json nodes = json::array();
  for (const Node& n : nodes_) {
    json j = {{"examples", n.examples}, {"rms", n.rms},
              {"coefficients", n.model.coefficients}, {"intercept", n.model.intercept}};
    if (n.feature >= 0) {
      j["feature"] = n.feature;
      j["threshold"] = n.threshold;
      j["left"] = n.left;
      j["right"] = n.right;
    }
    nodes.push_back(std::move(j));
  }
  json doc = {{"format", "midsize-model-tree"}, {"version", 1}, {"features", features_},
              {"target", target_}, {"nodes", std::move(nodes)}};
  if (!about_.empty()) doc["about"] = about_;
  return doc.dump() + "\n";
}

Result<ModelTree> ModelTree::from_json(std::string_view text, const std::string& file) {
  auto parsed = detail::parse_json(text, file);
  if (!parsed) return parsed.error();
  detail::JsonReader r(file);
  ModelTree tree;
  if (!r.expect_format(*parsed, "midsize-model-tree", 1) ||
      !r.string_list(*parsed, "features", tree.features_) ||
      !r.string_field(*parsed, "target", tree.target_))
    return r.error();
  if (const auto about = parsed->find("about"); about != parsed->end()) {
    if (!about->is_object()) return Error{"\"about\": not an object of words", file};
    for (const auto& [key, value] : about->items()) {
      if (!value.is_string()) return Error{"\"about\"." + key + ": not a string", file};
      tree.about_[key] = value.get<std::string>();
    }
  }
  const json* nodes = r.field(*parsed, "nodes", json::value_t::array);
  if (!nodes) return r.error();
  if (nodes->empty()) return Error{"\"nodes\": the tree has no nodes", file};
  if (tree.features_.empty()) return Error{"\"features\": the tree has no features", file};
  detail::TreeLinks links(nodes->size(), tree.features_.size(), file);
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    const json& j = (*nodes)[i];
    const std::string where = "nodes[" + std::to_string(i) + "]";
    Node n;
    long long examples = 0;
    if (!r.integer(j, "examples", examples, where) || !r.number(j, "rms", n.rms, where) ||
        !r.numbers(j, "coefficients", n.model.coefficients, where) ||
        !r.number(j, "intercept", n.model.intercept, where))
      return r.error();
    if (examples < 0) return Error{where + ".examples: negative", file};
    n.examples = static_cast<std::size_t>(examples);
    if (n.model.coefficients.size() != tree.features_.size())
      return Error{where + ".coefficients: " + std::to_string(n.model.coefficients.size()) +
                       " coefficients for " + std::to_string(tree.features_.size()) + " features",
                   file};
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
