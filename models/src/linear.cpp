#include "midsize/models/linear.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

namespace midsize::models {

int LinearModel::parameters() const {
  int n = 0;
  for (double c : coefficients) n += c != 0.0;
  return n;
}

namespace {

struct Moments {
  std::vector<double> mean, sd;  // per dataset column (sample deviation, n - 1)
  double y_mean = 0, y_sd = 0;
};

Moments moments(const Dataset& data, std::span<const std::size_t> rows, std::span<const int> features) {
  Moments m;
  m.mean.assign(data.dimensions(), 0.0);
  m.sd.assign(data.dimensions(), 0.0);
  const double n = static_cast<double>(rows.size());
  for (std::size_t i : rows) m.y_mean += data.y[i];
  m.y_mean /= n;
  double y_ss = 0;
  for (std::size_t i : rows) y_ss += (data.y[i] - m.y_mean) * (data.y[i] - m.y_mean);
  m.y_sd = rows.size() > 1 ? std::sqrt(y_ss / (n - 1)) : 0.0;
  for (int f : features) {
    double sum = 0;
    for (std::size_t i : rows) sum += data.at(i, static_cast<std::size_t>(f));
    const double mean = sum / n;
    double ss = 0;
    for (std::size_t i : rows) {
      const double d = data.at(i, static_cast<std::size_t>(f)) - mean;
      ss += d * d;
    }
    m.mean[static_cast<std::size_t>(f)] = mean;
    m.sd[static_cast<std::size_t>(f)] = rows.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  }
  return m;
}

// Least squares on the selected columns, standardised, the intercept kept
// out of the ridge; coefficients returned in the original scale.
LinearModel regress(const Dataset& data, std::span<const std::size_t> rows,
                    const std::vector<int>& selected, const Moments& m, double ridge) {
  LinearModel model;
  model.coefficients.assign(data.dimensions(), 0.0);
  model.intercept = m.y_mean;
  const Eigen::Index k = static_cast<Eigen::Index>(selected.size());
  if (k == 0) return model;
  Eigen::MatrixXd xtx = Eigen::MatrixXd::Zero(k, k);
  Eigen::VectorXd xty = Eigen::VectorXd::Zero(k);
  Eigen::VectorXd z(k);
  for (std::size_t i : rows) {
    for (Eigen::Index c = 0; c < k; ++c) {
      const auto f = static_cast<std::size_t>(selected[static_cast<std::size_t>(c)]);
      z[c] = (data.at(i, f) - m.mean[f]) / m.sd[f];
    }
    xtx.selfadjointView<Eigen::Lower>().rankUpdate(z);
    xty += z * data.y[i];
  }
  xtx = xtx.selfadjointView<Eigen::Lower>();
  Eigen::VectorXd b;
  // a singular system gets a larger ridge, as WEKA's regression does
  for (double r = ridge;; r *= 10) {
    Eigen::MatrixXd a = xtx;
    a.diagonal().array() += r;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
      b = ldlt.solve(xty);
      if (b.allFinite()) break;
    }
    if (r > 1e6) {
      b = Eigen::VectorXd::Zero(k);
      break;
    }
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    const auto f = static_cast<std::size_t>(selected[static_cast<std::size_t>(c)]);
    model.coefficients[f] = b[c] / m.sd[f];
    model.intercept -= model.coefficients[f] * m.mean[f];
  }
  return model;
}

double squared_error(const Dataset& data, std::span<const std::size_t> rows, const LinearModel& model) {
  double se = 0;
  for (std::size_t i : rows) {
    const double e = model.predict(data.row(i)) - data.y[i];
    se += e * e;
  }
  return se;
}

}  // namespace

LinearModel fit_linear(const Dataset& data, std::span<const std::size_t> rows,
                       std::span<const int> features, const LinearFitOptions& options) {
  MIDSIZE_ASSERT(!rows.empty());
  const Moments m = moments(data, rows, features);
  std::vector<int> selected;
  for (int f : features)
    if (m.sd[static_cast<std::size_t>(f)] > 0) selected.push_back(f);
  if (m.y_sd == 0) selected.clear();
  LinearModel model = regress(data, rows, selected, m, options.ridge);
  auto standardised = [&](int f) {
    return std::abs(model.coefficients[static_cast<std::size_t>(f)] * m.sd[static_cast<std::size_t>(f)] /
                    m.y_sd);
  };
  if (options.eliminate_colinear) {
    // an attribute whose standardised coefficient exceeds 1.5 is taken as colinear with others
    for (;;) {
      int worst = -1;
      double worst_value = 1.5;
      for (std::size_t c = 0; c < selected.size(); ++c) {
        if (standardised(selected[c]) > worst_value) {
          worst_value = standardised(selected[c]);
          worst = static_cast<int>(c);
        }
      }
      if (worst < 0) break;
      selected.erase(selected.begin() + worst);
      model = regress(data, rows, selected, m, options.ridge);
    }
  }
  if (options.select_attributes && !selected.empty()) {
    // drop the attribute with the smallest standardised coefficient while the
    // Akaike criterion (its error relative to the full model's, plus 2 per parameter) improves
    const double n = static_cast<double>(rows.size());
    const double parameters_full = static_cast<double>(selected.size()) + 1;
    const double full_se = squared_error(data, rows, model);
    double akaike = (n - parameters_full) + 2 * parameters_full;
    if (full_se > 0) {
      for (bool improved = true; improved && !selected.empty();) {
        improved = false;
        std::size_t smallest = 0;
        for (std::size_t c = 1; c < selected.size(); ++c)
          if (standardised(selected[c]) < standardised(selected[smallest])) smallest = c;
        std::vector<int> fewer = selected;
        fewer.erase(fewer.begin() + static_cast<std::ptrdiff_t>(smallest));
        LinearModel candidate = regress(data, rows, fewer, m, options.ridge);
        const double parameters = static_cast<double>(fewer.size()) + 1;
        const double candidate_akaike =
            squared_error(data, rows, candidate) / full_se * (n - parameters_full) + 2 * parameters;
        if (candidate_akaike < akaike) {
          akaike = candidate_akaike;
          selected = std::move(fewer);
          model = std::move(candidate);
          improved = true;
        }
      }
    }
  }
  return model;
}

}  // namespace midsize::models
