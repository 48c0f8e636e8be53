#pragma once
/// A table of examples for the learners: named numeric features and one
/// target, numeric (a duration in s) or nominal (a class such as
/// Fail/Success). Plain data: the learners, the experiments and the file
/// formats (JSON, ARFF for WEKA, CSV from a real robot's logs) share it.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "midsize/sim/result.hpp"

namespace midsize::models {

struct Dataset {
  std::string relation = "midsize";    // a name for the table (ARFF @relation)
  std::vector<std::string> features;   // one name per column, in column order
  std::string target = "time_s";       // the target's name
  std::vector<std::string> classes;    // empty: a numeric target; else its class names
  std::vector<double> x;               // row-major, size() × features.size()
  std::vector<double> y;               // the target; a class's index when nominal

  std::size_t size() const { return y.size(); }
  std::size_t dimensions() const { return features.size(); }
  bool nominal() const { return !classes.empty(); }
  std::span<const double> row(std::size_t i) const {
    return {x.data() + i * features.size(), features.size()};
  }
  double at(std::size_t i, std::size_t feature) const { return x[i * features.size() + feature]; }
  /// Appends one example; the row must have dimensions() values.
  void add(std::span<const double> values, double target_value);
  /// The examples at `indices`, in that order, with the same columns.
  Dataset subset(std::span<const std::size_t> indices) const;
  /// The same examples with only the named columns, in the order named (a feature-space comparison).
  Result<Dataset> project(const std::vector<std::string>& columns) const;
  /// Every value finite, a class index in range, the table rectangular and not empty.
  Result<bool> validate() const;
};

/// JSON: {"format": "midsize-dataset", "version": 1, "relation", "features", "target",
/// "classes", "rows": [[f..., target], ...]}. `file` names the source in errors.
std::string to_json(const Dataset& data);
Result<Dataset> dataset_from_json(std::string_view text, const std::string& file = {});

/// ARFF as WEKA reads it: numeric attributes, the target last (nominal
/// with its classes when the dataset is), values written exactly (17 significant digits).
std::string to_arff(const Dataset& data);
/// Reads numeric (and one nominal target) ARFF: `target` names the target
/// attribute ("" = the last one); every other attribute must be numeric.
Result<Dataset> dataset_from_arff(std::string_view text, const std::string& target = {},
                                  const std::string& file = {});
/// CSV with a header row of names; `target` names the target column ("" =
/// the last). A target column whose values are not all numbers becomes nominal.
Result<Dataset> dataset_from_csv(std::string_view text, const std::string& target = {},
                                 const std::string& file = {});
std::string to_csv(const Dataset& data);

/// Reads a whole file ("" and the system's reason when it cannot).
Result<std::string> read_text_file(const std::string& path);
/// Writes a whole file through a temporary and a rename, so no reader sees half of it.
Result<bool> write_text_file(const std::string& path, std::string_view text);

}  // namespace midsize::models
