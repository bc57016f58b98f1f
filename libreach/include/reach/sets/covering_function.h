// SPDX-License-Identifier: Apache-2.0
// The covering function p_K(x) = P(x in K) of a (random) set K over a finite state space
// (paper Sec. II: p_{gamma(xi_k)}(x) = E[1_{gamma(xi_k)}(x)]). For a deterministic set it is the
// indicator of K.
//
// Stored in the cheapest exact form: a constant (the empty set = 0, the whole space = 1), a
// one-byte-per-state indicator, or one Real per state. Values are validated to lie in [0, 1].
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "reach/core/types.h"

namespace reach {

class CoveringFunction {
 public:
  enum class Kind { Constant, Indicator, Dense };

  /// p(x) = value for every state (0 = empty set, 1 = whole space).
  static CoveringFunction constant(Index num_states, Real value);
  static CoveringFunction empty(Index num_states) { return constant(num_states, 0.0); }
  static CoveringFunction everything(Index num_states) { return constant(num_states, 1.0); }
  /// Indicator of a deterministic set: member[x] != 0 iff x in K.
  static CoveringFunction indicator(std::vector<std::uint8_t> member);
  /// Indicator of the listed states (out-of-range ids throw ModelError).
  static CoveringFunction indicator_of(Index num_states, std::span<const Index> states);
  /// Arbitrary covering function; throws ModelError naming the first state outside [0, 1].
  static CoveringFunction dense(std::vector<Real> p);
  /// The cheapest exact form of `p`: a constant if all values are equal, an indicator if all
  /// are 0 or 1, else dense (throws as dense()).
  static CoveringFunction compact(std::vector<Real> p);

  Kind kind() const { return kind_; }
  Index size() const { return size_; }
  Real operator[](Index x) const {
    switch (kind_) {
      case Kind::Constant:
        return constant_;
      case Kind::Indicator:
        return member_[static_cast<std::size_t>(x)] ? 1.0 : 0.0;
      case Kind::Dense:
        break;
    }
    return dense_[static_cast<std::size_t>(x)];
  }
  /// Raw storage for loops specialised by kind: the constant, the member bytes (Indicator) or
  /// the values (Dense); null where the kind does not store them.
  Real constant_value() const { return constant_; }
  const std::uint8_t* indicator_data() const { return member_.empty() ? nullptr : member_.data(); }
  const Real* dense_data() const { return dense_.empty() ? nullptr : dense_.data(); }
  /// The covering function of the complement: 1 - p (exact for constants and indicators).
  CoveringFunction complement() const;
  /// All values as a vector (for output).
  std::vector<Real> to_vector() const;
  /// First state where this > other + tolerance, or -1 if this <= other everywhere.
  Index first_violation_of_subset(const CoveringFunction& other, Real tolerance = 0) const;

 private:
  CoveringFunction() = default;

  Kind kind_ = Kind::Constant;
  Index size_ = 0;
  Real constant_ = 0;
  std::vector<std::uint8_t> member_;
  std::vector<Real> dense_;
};

}  // namespace reach
