// Fuzz target: any bytes given to the model and dataset readers (model
// trees, decision trees, datasets as JSON, ARFF and CSV) are refused with a
// reason or accepted as something that predicts without going out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/models/dataset.hpp"
#include "midsize/models/decision_tree.hpp"
#include "midsize/models/model_tree.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace models = midsize::models;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (auto tree = models::ModelTree::from_json(text, "fuzz")) {
    const std::vector<double> x(tree->features().size(), 0.5);
    (void)tree->predict(x);
    (void)tree->rules();
    (void)tree->to_rules_string();
  } else if (tree.error().reason.empty()) {
    __builtin_trap();
  }
  if (auto tree = models::DecisionTree::from_json(text, "fuzz")) {
    const std::vector<double> x(tree->features().size(), 0.5);
    const int c = tree->predict(x);
    if (c < 0 || c >= static_cast<int>(tree->classes().size())) __builtin_trap();
  }
  for (auto d : {models::dataset_from_json(text, "fuzz"), models::dataset_from_arff(text, "", "fuzz"),
                 models::dataset_from_csv(text, "", "fuzz")}) {
    if (d && !d->validate()) __builtin_trap();  // nothing half-loaded is handed out
  }
  return 0;
}
