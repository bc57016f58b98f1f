#include "reach/surveillance/evader.h"

#include <algorithm>
#include <cmath>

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
  if (sigma_ == 0) return 0;
  // The truncated normal by inversion: one draw per sample, portable (core/random.h), and no
  // rejection loop, so any bound > 0 works.
  const double w = sigma_ * normal_quantile(below_ + uniform_open01(rng) * (1 - 2 * below_));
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

}  // namespace

std::vector<Marginal> evader_marginals(const UnicycleModel& m, const EvaderState& start,
                                       Index horizon, const GroundGrid& grid, Index samples,
                                       std::uint64_t seed, CellPosition position,
                                       StartUncertainty start_sd) {
  m.validate();
  REACH_THROW_UNLESS(samples >= 1, ModelError, "evader: samples must be >= 1");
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
  // The inner loop runs samples x (N + 1) times: grid constants are hoisted out of it.
  for (Index s = 0; s < samples; ++s) {
    EvaderState e = start;
    if (start_sd.position_sd > 0 || start_sd.heading_sd > 0) {
      // Inversion draws, as everywhere in the samplers (portable across standard libraries).
      e.x += start_sd.position_sd * normal_quantile(uniform_open01(rng));
      e.y += start_sd.position_sd * normal_quantile(uniform_open01(rng));
      e.phi += start_sd.heading_sd * normal_quantile(uniform_open01(rng));
    }
    for (Index k = 0; k <= horizon; ++k) {
      if (k > 0) {
        e = step(m, e, turn_rate(rng));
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
    mk.lo = Eigen::Vector2d::Constant(INFINITY);
    mk.hi = Eigen::Vector2d::Constant(-INFINITY);
    // The box's cells and the overflow's, merged in increasing flat order, with the overflow's
    // counts and position sums gathered per cell (their order of summation is the samples').
    std::stable_sort(c.overflow.begin(), c.overflow.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::size_t o = 0;
    double cumulative = 0;
    auto emit = [&](Index cell, std::uint32_t n, const Eigen::Vector2d& sum) {
      mk.cells.push_back(cell);
      mk.probability.push_back(static_cast<double>(n) * inv);
      mk.center.push_back(means ? Eigen::Vector2d(sum / static_cast<double>(n))
                                : grid.center(cell));
      mk.lo = mk.lo.cwiseMin(mk.center.back());
      mk.hi = mk.hi.cwiseMax(mk.center.back());
      cumulative += mk.probability.back();
      mk.cumulative.push_back(cumulative);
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
  // At k = 0 the start is known exactly (the paper's Table I): the histogram would move it to
  // its cell's centre, which flips visibility for footprints that pass within a cell of it.
  // (For k >= 1 the cells stand for their samples; docs/surveillance.md measures that effect.)
  // Likewise at any step where every sample fell in one cell and none outside (step 1 from a
  // known state is deterministic: x' = x + v sin(phi) dt uses the current heading): the mean of
  // the samples is the position, which the receding-horizon controller re-solves from.
  for (std::size_t k = 0; k < out.size(); ++k) {
    Marginal& mk = out[k];
    if (mk.cells.size() != 1 || steps[k].outside != 0) continue;
    if (k == 0 && (start_sd.position_sd > 0 || start_sd.heading_sd > 0)) {
      mk.center[0] = mk.mean;
      mk.lo = mk.hi = mk.center[0];
      continue;
    }
    mk.center[0] = k == 0 ? Eigen::Vector2d(start.x, start.y) : mk.mean;
    mk.lo = mk.hi = mk.center[0];
  }
  return out;
}

}  // namespace reach::surveillance
