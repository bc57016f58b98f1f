// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/evader.h"

#include <algorithm>
#include <cmath>

#include <boost/random/sobol.hpp>

#include "marginal_assembly.h"
#include "reach/core/error.h"
#include "reach/core/normal.h"
#include "reach/core/random.h"

namespace reach::surveillance {

void UnicycleModel::validate() const {
  REACH_THROW_UNLESS(speed >= 0 && std::isfinite(speed), ModelError,
                     "evader: speed must be >= 0, got " << speed);
  REACH_THROW_UNLESS(dt > 0, ModelError, "evader: dt must be > 0, got " << dt);
  REACH_THROW_UNLESS(turn_rate_variance >= 0, ModelError,
                     "evader: turn-rate variance must be >= 0, got " << turn_rate_variance);
  REACH_THROW_UNLESS(turn_rate_bound > 0, ModelError,
                     "evader: turn-rate bound must be > 0, got " << turn_rate_bound);
  REACH_THROW_UNLESS(radius >= 0, ModelError, "evader: radius must be >= 0, got " << radius);
}

EvaderState step(const UnicycleModel& m, const EvaderState& s, double omega) {
  return {s.x + m.speed * std::sin(s.phi) * m.dt, s.y + m.speed * std::cos(s.phi) * m.dt,
          s.phi + omega * m.dt};
}

TurnRateSampler::TurnRateSampler(const UnicycleModel& m)
    : sigma_(std::sqrt(m.turn_rate_variance)), bound_(m.turn_rate_bound) {
  if (sigma_ > 0) below_ = normal_cdf(-bound_ / sigma_);
}

double TurnRateSampler::operator()(std::mt19937_64& rng) const {
  if (sigma_ == 0) return 0;  // no draw taken: the stream of a noiseless model is as before
  return from_uniform(uniform_open01(rng));
}

double TurnRateSampler::from_uniform(double u) const {
  if (sigma_ == 0) return 0;
  // The truncated normal by inversion: one draw per sample, portable (core/random.h), and no
  // rejection loop, so any bound > 0 works. Through from_uniforms, so that a turn drawn alone
  // is the same to the last bit as one drawn in a batch.
  double w = 0;
  from_uniforms(std::span<const double>(&u, 1), std::span<double>(&w, 1));
  return w;
}

void TurnRateSampler::from_uniforms(std::span<const double> u, std::span<double> omega) const {
  REACH_THROW_UNLESS(u.size() == omega.size(), ModelError,
                     "evader: " << u.size() << " uniforms for " << omega.size() << " turn rates");
  if (sigma_ == 0) {
    std::fill(omega.begin(), omega.end(), 0.0);
    return;
  }
  // As from_uniform, lane by lane, with the batch quantile (core/normal.h).
  for (std::size_t t = 0; t < u.size(); ++t)
    omega[t] = below_ + u[t] * (1 - 2 * below_);
  normal_quantiles(omega, omega);
  for (auto& w : omega)
    w = std::clamp(sigma_ * w, -bound_, bound_);
}

double sample_turn_rate(const UnicycleModel& m, std::mt19937_64& rng) {
  return TurnRateSampler(m)(rng);
}

Index GroundGrid::nx() const {
  return static_cast<Index>(std::llround((x_hi - x_lo) / cell));
}
Index GroundGrid::ny() const {
  return static_cast<Index>(std::llround((y_hi - y_lo) / cell));
}

Index GroundGrid::cell_of(double x, double y) const {
  if (!(x >= x_lo && x <= x_hi && y >= y_lo && y <= y_hi)) return -1;
  const Index i = std::min(nx() - 1, static_cast<Index>((x - x_lo) / cell));
  const Index j = std::min(ny() - 1, static_cast<Index>((y - y_lo) / cell));
  return j * nx() + i;
}

Eigen::Vector2d GroundGrid::center(Index flat) const {
  const Index i = flat % nx(), j = flat / nx();
  return {x_lo + (static_cast<double>(i) + 0.5) * cell,
          y_lo + (static_cast<double>(j) + 0.5) * cell};
}

Eigen::Vector2d Marginal::sample(std::mt19937_64& rng) const {
  const double v = uniform01(rng);
  auto it = std::upper_bound(cumulative.begin(), cumulative.end(), v);
  if (it == cumulative.end()) return {NAN, NAN};  // the mass outside the arena
  return center[static_cast<std::size_t>(it - cumulative.begin())];
}

namespace {

// Counters of one step over the cells an evader can reach by then: a box of the ground grid
// around the start, |displacement| <= v dt k, widened by 3 standard deviations of an uncertain
// start. Samples beyond it (about 1% of uncertain starts) go to a list merged in at the end, so
// the histogram is exact whatever the box. Dense counters over the whole arena (10 x 75 900 cells)
// cost 7 ms in fresh pages, more than sampling 5 000 trajectories.
struct StepCounts {
  Index i0 = 0, j0 = 0, w = 0, h = 0;  // the box: cells [i0, i0 + w) x [j0, j0 + h)
  std::vector<std::uint32_t> count;
  std::vector<Eigen::Vector2d> sum;  // per cell, when cells stand at their samples' means
  std::vector<std::pair<Index, Eigen::Vector2d>> overflow;  // (flat cell, position)
  Index outside = 0;
  Eigen::Vector2d total = Eigen::Vector2d::Zero();

  void add(Index i, Index j, Index nx, const Eigen::Vector2d& p, bool means) {
    const Index bi = i - i0, bj = j - j0;
    if (bi < 0 || bi >= w || bj < 0 || bj >= h) {
      overflow.emplace_back(j * nx + i, p);
      return;
    }
    const auto at = static_cast<std::size_t>(bj * w + bi);
    ++count[at];
    if (means) sum[at] += p;
  }
};

// Points of the Sobol sequence with a random digital shift: the shift (one random 64-bit word
// per dimension, XORed into every point) keeps the net's structure and makes each coordinate
// uniform on (0, 1), so averages over the points are unbiased (randomised quasi-Monte Carlo).
static_assert(kSobolMaxDimension == BOOST_RANDOM_SOBOL_MAX_DIMENSION,
              "evader.h states the Sobol tables' dimension without including Boost");
class QuasiRandomDraws {
 public:
  QuasiRandomDraws(Index dimensions, std::mt19937_64& rng)
      : sobol_(static_cast<unsigned>(std::max<Index>(dimensions, 1))),
        shift_(static_cast<std::size_t>(dimensions)),
        point_(shift_.size()) {
    for (auto& s : shift_)
      s = rng();
  }
  void next_point() {
    for (std::size_t d = 0; d < point_.size(); ++d)
      point_[d] = sobol_() ^ shift_[d];
  }
  // The top 53 bits, centred in their interval: never 0 or 1.
  double at(Index d) const {
    return (static_cast<double>(point_[static_cast<std::size_t>(d)] >> 11) + 0.5) * 0x1p-53;
  }

 private:
  boost::random::sobol sobol_;
  std::vector<std::uint64_t> shift_, point_;
};

// sin a and cos a for |a| <= kSmallTurn by their Taylor series to a^17 and a^18 (the first terms
// left out are below 2e-19 there): straight-line arithmetic, vectorised over a block.
constexpr double kSmallTurn = 0.8;
inline void small_angle_sincos(double a, double& sin_a, double& cos_a) {
  // (-1)^n / (2n+1)! and (-1)^n / (2n)!, highest n first.
  constexpr double kSin[] = {1.0 / 355687428096000.0,
                             -1.0 / 1307674368000.0,
                             1.0 / 6227020800.0,
                             -1.0 / 39916800.0,
                             1.0 / 362880.0,
                             -1.0 / 5040.0,
                             1.0 / 120.0,
                             -1.0 / 6.0,
                             1.0};
  constexpr double kCos[] = {-1.0 / 6402373705728000.0,
                             1.0 / 20922789888000.0,
                             -1.0 / 87178291200.0,
                             1.0 / 479001600.0,
                             -1.0 / 3628800.0,
                             1.0 / 40320.0,
                             -1.0 / 720.0,
                             1.0 / 24.0,
                             -1.0 / 2.0,
                             1.0};
  const double a2 = a * a;
  double s = 0, c = 0;
  for (double k : kSin)
    s = s * a2 + k;
  for (double k : kCos)
    c = c * a2 + k;
  sin_a = a * s;
  cos_a = c;
}

// The sines and cosines of the headings after a turn by omega[t] dt (t < lanes), by the
// angle-addition formulas: no call per draw, and the same values as sin and cos of the summed
// heading to a few ulp (positions move by under 1e-15 m over a horizon).
void turn_headings(const std::vector<double>& omega, double dt, std::vector<double>& sin_phi,
                   std::vector<double>& cos_phi, std::size_t lanes, bool small_turns) {
  auto turn = [&](std::size_t t, double sa, double ca) {
    const double s = sin_phi[t], c = cos_phi[t];
    sin_phi[t] = s * ca + c * sa;
    cos_phi[t] = c * ca - s * sa;
  };
  if (small_turns) {
    for (std::size_t t = 0; t < lanes; ++t) {
      double sa, ca;
      small_angle_sincos(omega[t] * dt, sa, ca);
      turn(t, sa, ca);
    }
  } else {
    for (std::size_t t = 0; t < lanes; ++t)
      turn(t, std::sin(omega[t] * dt), std::cos(omega[t] * dt));
  }
}

}  // namespace

namespace detail {

void begin_marginal(Marginal& m) {
  m.lo = Eigen::Vector2d::Constant(INFINITY);
  m.hi = Eigen::Vector2d::Constant(-INFINITY);
}

void append_cell(Marginal& m, Index cell, double probability, const Eigen::Vector2d& center) {
  m.cells.push_back(cell);
  m.probability.push_back(probability);
  m.center.push_back(center);
  m.lo = m.lo.cwiseMin(center);
  m.hi = m.hi.cwiseMax(center);
  m.cumulative.push_back((m.cumulative.empty() ? 0.0 : m.cumulative.back()) + probability);
}

void pin_exact_positions(std::vector<Marginal>& marginals, const EvaderState& start,
                         const StartUncertainty& start_sd) {
  // (For k >= 1 the cells stand for their samples; docs/surveillance.md measures that effect.)
  const bool uncertain = start_sd.position_sd > 0 || start_sd.heading_sd > 0;
  for (std::size_t k = 0; k < marginals.size(); ++k) {
    Marginal& mk = marginals[k];
    if (mk.cells.size() != 1 || mk.outside != 0) continue;
    mk.center[0] = k == 0 && !uncertain ? Eigen::Vector2d(start.x, start.y) : mk.mean;
    mk.lo = mk.hi = mk.center[0];
  }
}

}  // namespace detail

namespace {

// Per step, the box of cells an evader can reach by then (its counters); samples outside it go
// to the step's overflow list.
std::vector<StepCounts> step_boxes(const UnicycleModel& m, const EvaderState& start, Index horizon,
                                   const GroundGrid& grid, StartUncertainty start_sd, bool means) {
  const Index nx = grid.nx(), ny = grid.ny();
  const double inv_cell = 1.0 / grid.cell;
  std::vector<StepCounts> steps(static_cast<std::size_t>(horizon) + 1);
  for (Index k = 0; k <= horizon; ++k) {
    StepCounts& c = steps[static_cast<std::size_t>(k)];
    const double reach = m.speed * m.dt * static_cast<double>(k) + 3 * start_sd.position_sd;
    auto cell_index = [&](double v, double lo, Index n) {
      const double f = std::floor((v - lo) * inv_cell);
      return static_cast<Index>(std::clamp(f, 0.0, static_cast<double>(n - 1)));
    };
    if (std::isfinite(reach) && std::isfinite(start.x) && std::isfinite(start.y)) {
      // One cell of margin each side for rounding at the box's edge.
      c.i0 = std::max<Index>(0, cell_index(start.x - reach, grid.x_lo, nx) - 1);
      c.j0 = std::max<Index>(0, cell_index(start.y - reach, grid.y_lo, ny) - 1);
      c.w = std::min(nx, cell_index(start.x + reach, grid.x_lo, nx) + 2) - c.i0;
      c.h = std::min(ny, cell_index(start.y + reach, grid.y_lo, ny) + 2) - c.j0;
    }
    c.count.assign(static_cast<std::size_t>(c.w * c.h), 0);
    if (means) c.sum.assign(c.count.size(), Eigen::Vector2d::Zero());
  }
  return steps;
}

// The trajectories, counted into `steps`.
void sample_trajectories(const UnicycleModel& m, const EvaderState& start, Index horizon,
                         const GroundGrid& grid, Index samples, std::uint64_t seed,
                         StartUncertainty start_sd, SampleSequence sequence, bool means,
                         std::vector<StepCounts>& steps) {
  const bool uncertain = start_sd.position_sd > 0 || start_sd.heading_sd > 0;
  const Index dimensions = horizon + (uncertain ? 3 : 0);
  const Index nx = grid.nx(), ny = grid.ny();
  const double inv_cell = 1.0 / grid.cell;
  const TurnRateSampler turn_rate(m);
  std::mt19937_64 rng(seed);
  QuasiRandomDraws quasi(sequence == SampleSequence::Sobol ? dimensions : 0, rng);
  // Draw d of the current trajectory, in (0, 1).
  auto uniform = [&](Index d) {
    return sequence == SampleSequence::Sobol ? quasi.at(d) : uniform_open01(rng);
  };
  const Index first_turn = uncertain ? 3 : 0;
  const bool noiseless = turn_rate.noiseless();
  // Trajectories go in blocks, step by step across the block, so that the turn rates' quantiles
  // and the headings' sines are straight-line loops over the block (vectorised) rather than one
  // call per draw. The draws are taken in the order of trajectory after trajectory, as always.
  constexpr Index kBlock = 64;
  const auto turns = static_cast<std::size_t>(horizon);
  std::vector<double> u(turns * kBlock), omega(kBlock), px(kBlock), py(kBlock), sin_phi(kBlock),
      cos_phi(kBlock);
  const bool small_turns = m.turn_rate_bound * m.dt <= kSmallTurn;
  for (Index first = 0; first < samples; first += kBlock) {
    const Index n = std::min(kBlock, samples - first);
    const auto lanes = static_cast<std::size_t>(n);
    for (std::size_t t = 0; t < lanes; ++t) {
      EvaderState e = start;
      if (sequence == SampleSequence::Sobol) quasi.next_point();
      if (uncertain) {
        // Inversion draws, as everywhere in the samplers (portable across standard libraries).
        e.x += start_sd.position_sd * normal_quantile(uniform(0));
        e.y += start_sd.position_sd * normal_quantile(uniform(1));
        e.phi += start_sd.heading_sd * normal_quantile(uniform(2));
      }
      // A noiseless model draws no turns (the stream is as before the option existed).
      for (std::size_t k = 0; k < turns && !noiseless; ++k)
        u[k * kBlock + t] = uniform(first_turn + static_cast<Index>(k));
      px[t] = e.x;
      py[t] = e.y;
      sin_phi[t] = std::sin(e.phi);
      cos_phi[t] = std::cos(e.phi);
    }
    for (Index k = 0; k <= horizon; ++k) {
      if (k > 0) {
        // Eq. (10): the position moves along the current heading, then the heading turns.
        for (std::size_t t = 0; t < lanes; ++t) {
          px[t] += m.speed * sin_phi[t] * m.dt;
          py[t] += m.speed * cos_phi[t] * m.dt;
        }
        // (The last turn moves no position within the horizon: its draw is taken, not used.)
        if (!noiseless && k < horizon) {
          const std::span<const double> uk(u.data() + (k - 1) * kBlock, lanes);
          turn_rate.from_uniforms(uk, std::span<double>(omega.data(), lanes));
          turn_headings(omega, m.dt, sin_phi, cos_phi, lanes, small_turns);
        }
      }
      StepCounts& c = steps[static_cast<std::size_t>(k)];
      for (std::size_t t = 0; t < lanes; ++t) {
        const double x = px[t], y = py[t];
        c.total += Eigen::Vector2d(x, y);
        if (!(x >= grid.x_lo && x <= grid.x_hi && y >= grid.y_lo && y <= grid.y_hi)) {
          ++c.outside;
          continue;
        }
        const Index i = std::min(nx - 1, static_cast<Index>((x - grid.x_lo) * inv_cell));
        const Index j = std::min(ny - 1, static_cast<Index>((y - grid.y_lo) * inv_cell));
        c.add(i, j, nx, Eigen::Vector2d(x, y), means);
      }
    }
  }
}

// The counts as marginals: the box's cells and the overflow's, merged in increasing flat order.
std::vector<Marginal> counts_to_marginals(std::vector<StepCounts>& steps, Index samples,
                                          const GroundGrid& grid, bool means) {
  const Index nx = grid.nx(), ny = grid.ny();
  const auto horizon = static_cast<Index>(steps.size()) - 1;
  std::vector<Marginal> out(static_cast<std::size_t>(horizon) + 1);
  const double inv = 1.0 / static_cast<double>(samples);
  for (std::size_t k = 0; k < out.size(); ++k) {
    StepCounts& c = steps[k];
    Marginal& mk = out[k];
    mk.outside = static_cast<double>(c.outside) * inv;
    mk.mean = c.total * inv;
    detail::begin_marginal(mk);
    // The box's cells and the overflow's, merged in increasing flat order, with the overflow's
    // counts and position sums gathered per cell (their order of summation is the samples').
    std::stable_sort(c.overflow.begin(), c.overflow.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::size_t o = 0;
    auto emit = [&](Index cell, std::uint32_t n, const Eigen::Vector2d& sum) {
      detail::append_cell(
          mk, cell, static_cast<double>(n) * inv,
          means ? Eigen::Vector2d(sum / static_cast<double>(n)) : grid.center(cell));
    };
    auto emit_overflow_below = [&](Index limit) {
      while (o < c.overflow.size() && c.overflow[o].first < limit) {
        const Index cell = c.overflow[o].first;
        std::uint32_t n = 0;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (; o < c.overflow.size() && c.overflow[o].first == cell; ++o, ++n)
          sum += c.overflow[o].second;
        emit(cell, n, sum);
      }
    };
    for (Index bj = 0; bj < c.h; ++bj) {
      for (Index bi = 0; bi < c.w; ++bi) {
        const auto at = static_cast<std::size_t>(bj * c.w + bi);
        const std::uint32_t n = c.count[at];
        if (n == 0) continue;
        const Index cell = (c.j0 + bj) * nx + c.i0 + bi;
        emit_overflow_below(cell);
        emit(cell, n, means ? c.sum[at] : Eigen::Vector2d::Zero());
      }
    }
    emit_overflow_below(nx * ny);
  }
  return out;
}

}  // namespace

std::vector<Marginal> evader_marginals(const UnicycleModel& m, const EvaderState& start,
                                       Index horizon, const GroundGrid& grid, Index samples,
                                       std::uint64_t seed, CellPosition position,
                                       StartUncertainty start_sd, SampleSequence sequence) {
  m.validate();
  REACH_THROW_UNLESS(samples >= 1, ModelError, "evader: samples must be >= 1");
  const bool uncertain = start_sd.position_sd > 0 || start_sd.heading_sd > 0;
  const Index dimensions = horizon + (uncertain ? 3 : 0);
  REACH_THROW_UNLESS(sequence == SampleSequence::Pseudo || dimensions <= kSobolMaxDimension,
                     ModelError,
                     "evader: the Sobol sequence has directions for "
                         << kSobolMaxDimension << " draws per trajectory; this horizon needs "
                         << dimensions << " (use \"sequence\": \"pseudo\")");
  REACH_THROW_UNLESS(grid.nx() >= 1 && grid.ny() >= 1, ModelError,
                     "evader: the ground grid has no cells");
  const bool means = position == CellPosition::SampleMean;
  std::vector<StepCounts> steps = step_boxes(m, start, horizon, grid, start_sd, means);
  sample_trajectories(m, start, horizon, grid, samples, seed, start_sd, sequence, means, steps);
  std::vector<Marginal> out = counts_to_marginals(steps, samples, grid, means);
  detail::pin_exact_positions(out, start, start_sd);
  return out;
}

}  // namespace reach::surveillance
