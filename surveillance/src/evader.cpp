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
  // rejection loop, so any bound > 0 works.
  const double w = sigma_ * normal_quantile(below_ + u * (1 - 2 * below_));
  return std::clamp(w, -bound_, bound_);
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
  const TurnRateSampler turn_rate(m);
  std::mt19937_64 rng(seed);
  QuasiRandomDraws quasi(sequence == SampleSequence::Sobol ? dimensions : 0, rng);
  // Draw d of the current trajectory, in (0, 1).
  auto uniform = [&](Index d) {
    return sequence == SampleSequence::Sobol ? quasi.at(d) : uniform_open01(rng);
  };
  // The inner loop runs samples x (N + 1) times: grid constants are hoisted out of it.
  for (Index s = 0; s < samples; ++s) {
    EvaderState e = start;
    if (sequence == SampleSequence::Sobol) quasi.next_point();
    if (uncertain) {
      // Inversion draws, as everywhere in the samplers (portable across standard libraries).
      e.x += start_sd.position_sd * normal_quantile(uniform(0));
      e.y += start_sd.position_sd * normal_quantile(uniform(1));
      e.phi += start_sd.heading_sd * normal_quantile(uniform(2));
    }
    const Index first_turn = uncertain ? 3 : 0;
    for (Index k = 0; k <= horizon; ++k) {
      if (k > 0) {
        // (The pseudo-random path draws as before this option existed: the pins stand.)
        e = step(m, e,
                 sequence == SampleSequence::Sobol
                     ? turn_rate.from_uniform(quasi.at(first_turn + k - 1))
                     : turn_rate(rng));
      }
      StepCounts& c = steps[static_cast<std::size_t>(k)];
      const double x = e.x, y = e.y;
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
  detail::pin_exact_positions(out, start, start_sd);
  return out;
}

}  // namespace reach::surveillance
