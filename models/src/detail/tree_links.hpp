#pragma once
// The links of a tree file's nodes, checked as they are read: a split names
// a feature that exists, and both its children are later nodes that no other
// node references; in the end every node but the root has its one parent.
// Shared by the model-tree and decision-tree readers.

#include <optional>
#include <string>
#include <vector>

#include "detail/json_errors.hpp"

namespace midsize::models::detail {

struct SplitLinks {
  int feature = -1;  // -1: the node is a leaf
  double threshold = 0;
  int left = -1, right = -1;
};

class TreeLinks {
 public:
  TreeLinks(std::size_t nodes, std::size_t features, std::string file)
      : parents_(nodes, 0), features_(features), file_(std::move(file)) {}

  /// Node `i`'s split, if it has one ("feature" present).
  std::optional<Error> read(const nlohmann::json& node, std::size_t i, JsonReader& r, SplitLinks& out) {
    if (!node.contains("feature")) return std::nullopt;
    const std::string where = "nodes[" + std::to_string(i) + "]";
    long long feature = 0, left = 0, right = 0;
    if (!r.integer(node, "feature", feature, where) || !r.number(node, "threshold", out.threshold, where) ||
        !r.integer(node, "left", left, where) || !r.integer(node, "right", right, where))
      return r.error();
    if (feature < 0 || feature >= static_cast<long long>(features_))
      return Error{where + ".feature: " + std::to_string(feature) + " is not a feature index (0.." +
                       std::to_string(features_ - 1) + ")",
                   file_};
    for (long long child : {left, right}) {
      if (child <= static_cast<long long>(i) || child >= static_cast<long long>(parents_.size()))
        return Error{where + ": references node " + std::to_string(child) + ", which is missing or not below it",
                     file_};
      if (++parents_[static_cast<std::size_t>(child)] > 1)
        return Error{where + ": node " + std::to_string(child) + " has two parents", file_};
    }
    out.feature = static_cast<int>(feature);
    out.left = static_cast<int>(left);
    out.right = static_cast<int>(right);
    return std::nullopt;
  }

  /// A node (other than the root) that no node references.
  std::optional<Error> orphan() const {
    for (std::size_t i = 1; i < parents_.size(); ++i)
      if (parents_[i] == 0) return Error{"nodes[" + std::to_string(i) + "]: no node references it", file_};
    return std::nullopt;
  }

 private:
  std::vector<int> parents_;
  std::size_t features_;
  std::string file_;
};

}  // namespace midsize::models::detail
