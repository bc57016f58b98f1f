// SPDX-License-Identifier: Apache-2.0
// Sets over the states (x, q) of a grid model — deterministic shapes, random shapes, and their
// combinations — with two views:
//   covering(x, q, k)        p_{K_k}(x, q) = P((x, q) in K_k), exact (or by stated sampling)
//   contains(x, q, k, draw)  membership for one drawn realisation of the random parameters
// The first builds the covering functions the DP needs (evaluated at cell centers); the second
// lets Monte Carlo run on the continuous model with the sets as they really are.
//
// Random parameters of different random leaves are independent, and independent across steps
// (the paper's decoupled assumption). So union, intersection and complement have exact covering
// functions: 1 - prod(1 - p_i), prod p_i, 1 - p — provided no random leaf occurs twice in one
// expression (parse-time error). One leaf may be shared by the target and the safe set (a named
// set), which keeps K inside K' in every realisation.
#pragma once

#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "reach/core/types.h"
#include "reach/expr/expression.h"

namespace reach {

/// Parameters drawn for each random leaf at one step, indexed by the leaf's id.
using SetDraw = std::vector<std::vector<Real>>;

class StateSet {
 public:
  virtual ~StateSet() = default;
  virtual Real covering(const Real* x, Index mode, Index k) const = 0;
  virtual bool contains(const Real* x, Index mode, Index k, const SetDraw& draw) const = 0;
  /// Draws the parameters of this set's random leaves for step k into `draw`, which the host
  /// has sized (size_draw): draw[id] exists for every id this set reports.
  virtual void sample(Index k, std::mt19937_64& rng, SetDraw& draw) const {
    (void)k, (void)rng, (void)draw;
  }
  virtual bool is_random() const { return false; }
  /// True if the set (or its distribution) changes with the step k.
  virtual bool depends_on_step() const { return false; }
  /// Ids of the random leaves below (each at most once per expression).
  virtual void collect_random_leaves(std::vector<Index>& ids) const { (void)ids; }
  /// Largest standard error of covering() when it is estimated by sampling (0 = exact).
  virtual Real covering_standard_error() const { return 0; }
  /// Bounds {min, max} of covering(x, mode, k) over the open box lo < x < hi (every axis; an axis
  /// with lo == hi is that coordinate), the true extremes inside, rounding included: what the
  /// interval abstraction needs of a set (docs/bounds.md, "Sets over regions"). The extremes
  /// over the closed box are always sound answers; the open box's are tighter where the set's
  /// boundary runs along a face (a box whose edge is a cell edge). nullopt if the set cannot
  /// bound itself (a sampled covering function; a plugin's set that does not override this): a
  /// bounds solve then refuses the set by name.
  virtual std::optional<std::pair<Real, Real>> covering_range(const Real* lo, const Real* hi,
                                                              Index mode, Index k) const {
    (void)lo, (void)hi, (void)mode, (void)k;
    return std::nullopt;
  }
};

using StateSetPtr = std::shared_ptr<const StateSet>;

/// Grows `draw` to hold an entry for every random leaf `set` reports (collect_random_leaves), so
/// that a set's sample() can write draw[id] without resizing it. Call once per set, before
/// sampling.
void size_draw(const StateSet& set, SetDraw& draw);

/// Axis-aligned box over some axes (others unconstrained): lo_i <= x_{axes[i]} <= hi_i.
StateSetPtr make_box(std::vector<Index> axes, std::vector<Real> lo, std::vector<Real> hi);
/// Euclidean ball over some axes: |x_axes - center| <= radius.
StateSetPtr make_ball(std::vector<Index> axes, std::vector<Real> center, Real radius);
/// Polytope A x_axes <= b.
StateSetPtr make_polytope(std::vector<Index> axes, Eigen::MatrixXd A, Eigen::VectorXd b);
/// Points where `predicate` (over the axis names, then "k") is nonzero. A NaN value is a
/// ModelError naming `label` (e.g. the set's JSON pointer), the expression and the point.
StateSetPtr make_predicate(std::shared_ptr<const Expression> predicate, Index dimension,
                           std::string label = "expression");
StateSetPtr make_everything();
StateSetPtr make_nothing();
/// States whose discrete mode is one of `modes`.
StateSetPtr make_modes(std::vector<Index> modes);
StateSetPtr make_union(std::vector<StateSetPtr> children);
StateSetPtr make_intersection(std::vector<StateSetPtr> children);
StateSetPtr make_complement(StateSetPtr child);
/// A different set at each step k = 0..per_step.size()-1.
StateSetPtr make_time_indexed(std::vector<StateSetPtr> per_step);
/// Levels of sets from `set` down to its deepest leaf (1 for a set of no children). Shared
/// children count once per query: union, intersection, complement and time-indexed sets are
/// evaluated as a DAG, each distinct set below once (named sets may share one many times).
Index nesting_depth(const StateSet& set);

/// How the center of a random ball moves: Gaussian with a mean and isotropic standard deviation
/// per step (the last entry repeats for later steps). A random walk c_k = start + k drift +
/// sum of k N(0, s^2 I) steps is the case mean_k = start + k drift, sigma_k = s sqrt(k).
struct RandomCenter {
  std::vector<std::vector<Real>> mean;  ///< per step (at least one)
  std::vector<Real> sigma;              ///< per step (at least one), >= 0
  static RandomCenter random_walk(std::vector<Real> start, std::vector<Real> drift, Real sigma,
                                  Index horizon);
};

/// A ball of fixed radius whose center is random. covering() is exact (noncentral chi-square
/// CDF with #axes degrees of freedom, via Boost.Math) unless `samples` > 0, in which case it is
/// the fraction of `samples` seeded draws whose ball contains the point.
StateSetPtr make_random_ball(Index leaf_id, std::vector<Index> axes, RandomCenter center,
                             Real radius, Index samples = 0, std::uint64_t seed = 1);

}  // namespace reach
