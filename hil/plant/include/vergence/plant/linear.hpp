// Exact discretisation of the plant's linear parts.
//
// A continuous linear system x' = A x + B u whose input u is held constant over a step of length
// dt (zero-order hold — exactly what a PWM duty latched once per servo tick is) has the exact
// discrete form x[k+1] = Φ x[k] + Γ u[k] with Φ = exp(A dt) and Γ = ∫₀^dt exp(A s) ds B.
// Both come from one matrix exponential of the augmented matrix [[A, B], [0, 0]] dt (Van Loan,
// "Computing integrals involving the matrix exponential", IEEE TAC 1978), computed here by
// scaling and squaring with a Taylor series, once per model at construction.
#pragma once

#include <array>
#include <cstddef>

namespace vergence::plant {

// The three-state, two-input systems of the axis model: state (angle rad, speed rad/s,
// current A), input (terminal voltage V, external torque N·m).
inline constexpr std::size_t kStates = 3;
inline constexpr std::size_t kInputs = 2;

using StateVector = std::array<double, kStates>;
using InputVector = std::array<double, kInputs>;

struct ContinuousModel {
  std::array<std::array<double, kStates>, kStates> a{};
  std::array<std::array<double, kInputs>, kStates> b{};
};

class DiscreteModel {
 public:
  DiscreteModel() = default;
  // Discretises `model` for steps of dt_s seconds (dt_s > 0). Throws std::invalid_argument when
  // the model is not finite or so stiff (‖A dt‖ > 1e12) that it cannot be a physical axis.
  DiscreteModel(const ContinuousModel& model, double dt_s);

  StateVector step(const StateVector& x, const InputVector& u) const {
    StateVector next{};
    for (std::size_t r = 0; r < kStates; ++r) {
      double acc = 0.0;
      for (std::size_t c = 0; c < kStates; ++c)
        acc += phi_[r][c] * x[c];
      for (std::size_t c = 0; c < kInputs; ++c)
        acc += gamma_[r][c] * u[c];
      next[r] = acc;
    }
    return next;
  }

  const std::array<std::array<double, kStates>, kStates>& phi() const { return phi_; }
  const std::array<std::array<double, kInputs>, kStates>& gamma() const { return gamma_; }

 private:
  std::array<std::array<double, kStates>, kStates> phi_{};
  std::array<std::array<double, kInputs>, kStates> gamma_{};
};

}  // namespace vergence::plant
