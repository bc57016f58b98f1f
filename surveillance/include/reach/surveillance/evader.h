// SPDX-License-Identifier: Apache-2.0
// Evaders: unicycle robots of radius r moving at constant speed with a random turn rate
// (paper eq. (10)):
//   x' = x + v sin(phi) dt,  y' = y + v cos(phi) dt,  phi' = phi + Omega dt,
//   Omega ~ N(0, nu) truncated to |Omega| <= Omega_max, i.i.d. per step,
// where nu is the *variance* (the paper's N(0, pi/8) notation). Heading phi is measured from the
// +y axis towards +x. Units: meters, seconds, radians.
//
// Per-step marginals of the evader's center (the paper's decoupled approximation, Sec. IV) are
// computed by seeded sampling of whole trajectories, histogrammed on the ground grid; the
// histogram's error is measured against a run with ten times the samples
// (tests/surveillance/test_evader.cpp, docs/surveillance.md).
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "reach/core/types.h"

namespace reach::surveillance {

struct UnicycleModel {
  double speed = 0.24;                   ///< v (m/s)
  double dt = 0.25;                      ///< sampling time (s)
  double turn_rate_variance = M_PI / 8;  ///< nu (rad^2/s^2)
  double turn_rate_bound = M_PI;         ///< |Omega| <= this (rad/s)
  double radius = 0.06;                  ///< r (m)
  void validate() const;
};

struct EvaderState {
  double x = 0, y = 0, phi = 0;
};

/// One step of eq. (10) with turn rate omega.
EvaderState step(const UnicycleModel& m, const EvaderState& s, double omega);
/// Turn rates from the normal truncated to the bound, by inversion (one portable draw each),
/// with the truncation's constants computed once.
class TurnRateSampler {
 public:
  explicit TurnRateSampler(const UnicycleModel& m);
  double operator()(std::mt19937_64& rng) const;
  /// The turn rate at uniform u in (0, 1): the truncated normal's quantile.
  double from_uniform(double u) const;
  /// from_uniform of every u[t] into omega[t] (equal sizes; may be the same span), with the
  /// batch quantile: the same values to a few ulp, several times faster (core/normal.h).
  void from_uniforms(std::span<const double> u, std::span<double> omega) const;
  /// No noise: every turn rate is 0, and operator() draws nothing.
  bool noiseless() const { return sigma_ == 0; }

 private:
  double sigma_ = 0, bound_ = 0, below_ = 0;
};
/// One turn rate (TurnRateSampler for many).
double sample_turn_rate(const UnicycleModel& m, std::mt19937_64& rng);

/// The ground grid on which marginals are histogrammed: cells of size `cell` over the arena.
struct GroundGrid {
  double x_lo = 0, x_hi = 3.8, y_lo = 0, y_hi = 4.5, cell = 0.015;
  Index nx() const;
  Index ny() const;
  /// Flat index (row-major, y outer) of the cell containing (x, y), or -1 outside.
  Index cell_of(double x, double y) const;
  Eigen::Vector2d center(Index flat) const;
};

/// The distribution of an evader's center at one step, as a sparse histogram.
struct Marginal {
  std::vector<Index> cells;             ///< flat ground-grid cells with mass, increasing
  std::vector<double> probability;      ///< their probabilities
  std::vector<Eigen::Vector2d> center;  ///< their centers (at k = 0: the exact start)
  double outside = 0;                   ///< mass outside the arena (not visible anywhere)
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d lo, hi;  ///< bounding box of the listed centers
  /// Draws a center (a histogram cell center, or NaN if it fell outside the arena).
  Eigen::Vector2d sample(std::mt19937_64& rng) const;
  std::vector<double> cumulative;  ///< for sample()
};

/// Where a histogram cell's mass sits: at the cell's center (the paper's histogram), or at the
/// mean of the samples that fell in it (no rounding of positions to the grid; the receding-
/// horizon controller's re-solves use it, docs/hardware.md).
enum class CellPosition { Center, SampleMean };

/// Uncertainty of a start that was measured: each trajectory starts at start + N(0, sd^2) per
/// coordinate (x and y with `position_sd`, heading with `heading_sd`). Zero: the start is exact.
struct StartUncertainty {
  double position_sd = 0, heading_sd = 0;
};

/// Where the trajectories' uniform draws come from. Pseudo: independent draws (mt19937_64, the
/// paper's Monte Carlo). Sobol: randomised quasi-Monte Carlo, trajectory s being point s of the
/// Sobol sequence (Joe and Kuo's directions, Boost.Random) with one dimension per draw (the
/// start's three if uncertain, then one turn per step) and a random digital shift per dimension
/// from the seed, so that each draw is still uniform and the histogram unbiased, while the
/// points fill the space of turn sequences far more evenly than independent draws.
/// docs/surveillance.md measures it: for the mass of 15 cm squares, the mean squared error of
/// 4 to 6 times as many pseudo-random trajectories; for the largest covering error over all
/// camera states, 0.8 to 1.8 times lower.
enum class SampleSequence { Pseudo, Sobol };

/// The longest horizon (plus 3 for an uncertain start) the Sobol sequence has directions for.
inline constexpr Index kSobolMaxDimension = 3667;

/// Marginals for steps k = 0..horizon from `samples` trajectories started at `start`.
std::vector<Marginal> evader_marginals(const UnicycleModel& m, const EvaderState& start,
                                       Index horizon, const GroundGrid& grid, Index samples,
                                       std::uint64_t seed,
                                       CellPosition position = CellPosition::Center,
                                       StartUncertainty start_sd = {},
                                       SampleSequence sequence = SampleSequence::Pseudo);

}  // namespace reach::surveillance
