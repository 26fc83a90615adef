#include "vergence/plant/linear.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vergence::plant {

namespace {

constexpr std::size_t kAug = kStates + kInputs;
using Matrix = std::array<std::array<double, kAug>, kAug>;

Matrix multiply(const Matrix& lhs, const Matrix& rhs) {
  Matrix out{};
  for (std::size_t r = 0; r < kAug; ++r) {
    for (std::size_t k = 0; k < kAug; ++k) {
      const double v = lhs[r][k];
      if (v == 0.0) continue;
      for (std::size_t c = 0; c < kAug; ++c)
        out[r][c] += v * rhs[k][c];
    }
  }
  return out;
}

double max_row_sum(const Matrix& m) {
  double norm = 0.0;
  for (const auto& row : m) {
    double sum = 0.0;
    for (double v : row)
      sum += std::abs(v);
    norm = std::max(norm, sum);
  }
  return norm;
}

// exp(m) by scaling and squaring: scale so that ‖m‖ ≤ 1/8, sum the Taylor series to 18 terms
// (truncation error below 1e-30 relative), square back.
Matrix expm(Matrix m) {
  int squarings = 0;
  const double norm = max_row_sum(m);
  if (!std::isfinite(norm) || norm > 1e12) {
    throw std::invalid_argument("plant: a linear model is not finite or too stiff to discretise");
  }
  if (norm > 0.125) {
    squarings = static_cast<int>(std::ceil(std::log2(norm / 0.125)));
    const double scale = std::ldexp(1.0, -squarings);
    for (auto& row : m)
      for (double& v : row)
        v *= scale;
  }
  Matrix result{};
  Matrix term{};
  for (std::size_t i = 0; i < kAug; ++i) {
    result[i][i] = 1.0;
    term[i][i] = 1.0;
  }
  for (int k = 1; k <= 18; ++k) {
    term = multiply(term, m);
    const double inv_k = 1.0 / static_cast<double>(k);
    for (auto& row : term)
      for (double& v : row)
        v *= inv_k;
    for (std::size_t r = 0; r < kAug; ++r)
      for (std::size_t c = 0; c < kAug; ++c)
        result[r][c] += term[r][c];
  }
  for (int s = 0; s < squarings; ++s)
    result = multiply(result, result);
  for (const auto& row : result)
    for (double v : row)
      if (!std::isfinite(v)) {
        throw std::invalid_argument("plant: a linear model's discretisation overflowed");
      }
  return result;
}

}  // namespace

DiscreteModel::DiscreteModel(const ContinuousModel& model, double dt_s) {
  Matrix aug{};
  for (std::size_t r = 0; r < kStates; ++r) {
    for (std::size_t c = 0; c < kStates; ++c)
      aug[r][c] = model.a[r][c] * dt_s;
    for (std::size_t c = 0; c < kInputs; ++c)
      aug[r][kStates + c] = model.b[r][c] * dt_s;
  }
  const Matrix e = expm(aug);
  for (std::size_t r = 0; r < kStates; ++r) {
    for (std::size_t c = 0; c < kStates; ++c)
      phi_[r][c] = e[r][c];
    for (std::size_t c = 0; c < kInputs; ++c)
      gamma_[r][c] = e[r][kStates + c];
  }
}

}  // namespace vergence::plant
