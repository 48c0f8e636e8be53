#pragma once
/// Linear models as the model tree's nodes hold them, fitted by least squares
/// the way WEKA's LinearRegression does (it is what M5P calls): attributes
/// standardised, a tiny ridge, colinear attributes dropped, then greedy
/// elimination by the Akaike criterion (WEKA's "M5 method").

#include <cstddef>
#include <span>
#include <vector>

#include "midsize/models/dataset.hpp"

namespace midsize::models {

struct LinearModel {
  std::vector<double> coefficients;  // one per feature of the dataset; 0 = not used
  double intercept = 0;              // the target's unit (s)

  double predict(std::span<const double> x) const {
    double sum = intercept;
    for (std::size_t j = 0; j < coefficients.size(); ++j) sum += coefficients[j] * x[j];
    return sum;
  }
  /// Non-zero coefficients (the constant not counted).
  int parameters() const;
};

struct LinearFitOptions {
  double ridge = 1e-8;            // added to the standardised normal equations' diagonal
  bool eliminate_colinear = true; // drop attributes with a standardised coefficient > 1.5
  bool select_attributes = true;  // greedy elimination while the Akaike criterion improves
};

/// Fits the target of `rows` on the `features` (column indices) only. With no
/// features, or rows with no variance, the model is the rows' mean.
LinearModel fit_linear(const Dataset& data, std::span<const std::size_t> rows,
                       std::span<const int> features, const LinearFitOptions& options = {});

}  // namespace midsize::models
