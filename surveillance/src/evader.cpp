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

double sample_turn_rate(const UnicycleModel& m, std::mt19937_64& rng) {
  if (m.turn_rate_variance == 0) return 0;
  // The truncated normal by inversion: one draw per sample, portable (core/random.h), and no
  // rejection loop, so any bound > 0 works.
  const double sigma = std::sqrt(m.turn_rate_variance);
  const double below = normal_cdf(-m.turn_rate_bound / sigma);
  const double w = sigma * normal_quantile(below + uniform_open01(rng) * (1 - 2 * below));
  return std::clamp(w, -m.turn_rate_bound, m.turn_rate_bound);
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

std::vector<Marginal> evader_marginals(const UnicycleModel& m, const EvaderState& start,
                                       Index horizon, const GroundGrid& grid, Index samples,
                                       std::uint64_t seed, CellPosition position,
                                       StartUncertainty start_sd) {
  m.validate();
  REACH_THROW_UNLESS(samples >= 1, ModelError, "evader: samples must be >= 1");
  REACH_THROW_UNLESS(grid.nx() >= 1 && grid.ny() >= 1, ModelError,
                     "evader: the ground grid has no cells");
  // Dense counters per step (the arena grid is small: 253 x 300 cells for the paper's).
  const auto cells = static_cast<std::size_t>(grid.nx() * grid.ny());
  std::vector<std::vector<std::uint32_t>> counts(static_cast<std::size_t>(horizon) + 1,
                                                 std::vector<std::uint32_t>(cells, 0));
  std::vector<Index> outside(static_cast<std::size_t>(horizon) + 1, 0);
  std::vector<Eigen::Vector2d> sums(static_cast<std::size_t>(horizon) + 1, Eigen::Vector2d::Zero());
  // Per cell and step sums of the samples' positions, only when the cells stand at their means.
  const bool means = position == CellPosition::SampleMean;
  std::vector<std::vector<Eigen::Vector2d>> cell_sums(
      means ? static_cast<std::size_t>(horizon) + 1 : 0,
      std::vector<Eigen::Vector2d>(means ? cells : 0, Eigen::Vector2d::Zero()));
  std::mt19937_64 rng(seed);
  // The inner loop runs samples x (N + 1) times: grid constants are hoisted out of it.
  const Index nx = grid.nx(), ny = grid.ny();
  const double inv_cell = 1.0 / grid.cell;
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
        e = step(m, e, sample_turn_rate(m, rng));
      }
      const double x = e.x, y = e.y;
      sums[static_cast<std::size_t>(k)] += Eigen::Vector2d(x, y);
      if (!(x >= grid.x_lo && x <= grid.x_hi && y >= grid.y_lo && y <= grid.y_hi)) {
        ++outside[static_cast<std::size_t>(k)];
        continue;
      }
      const Index i = std::min(nx - 1, static_cast<Index>((x - grid.x_lo) * inv_cell));
      const Index j = std::min(ny - 1, static_cast<Index>((y - grid.y_lo) * inv_cell));
      ++counts[static_cast<std::size_t>(k)][static_cast<std::size_t>(j * nx + i)];
      if (means)
        cell_sums[static_cast<std::size_t>(k)][static_cast<std::size_t>(j * nx + i)] +=
            Eigen::Vector2d(x, y);
    }
  }
  std::vector<Marginal> out(static_cast<std::size_t>(horizon) + 1);
  const double inv = 1.0 / static_cast<double>(samples);
  for (std::size_t k = 0; k < out.size(); ++k) {
    Marginal& mk = out[k];
    mk.outside = static_cast<double>(outside[k]) * inv;
    mk.mean = sums[k] * inv;
    mk.lo = Eigen::Vector2d::Constant(INFINITY);
    mk.hi = Eigen::Vector2d::Constant(-INFINITY);
    double c = 0;
    for (std::size_t cell = 0; cell < cells; ++cell) {
      const std::uint32_t n = counts[k][cell];
      if (n == 0) continue;
      mk.cells.push_back(static_cast<Index>(cell));
      mk.probability.push_back(static_cast<double>(n) * inv);
      mk.center.push_back(means ? Eigen::Vector2d(cell_sums[k][cell] / static_cast<double>(n))
                                : grid.center(static_cast<Index>(cell)));
      mk.lo = mk.lo.cwiseMin(mk.center.back());
      mk.hi = mk.hi.cwiseMax(mk.center.back());
      c += mk.probability.back();
      mk.cumulative.push_back(c);
    }
  }
  // At k = 0 the start is known exactly (the paper's Table I): the histogram would move it to
  // its cell's centre, which flips visibility for footprints that pass within a cell of it.
  // (For k >= 1 the cells stand for their samples; docs/surveillance.md measures that effect.)
  // Likewise at any step where every sample fell in one cell and none outside (step 1 from a
  // known state is deterministic: x' = x + v sin(phi) dt uses the current heading): the mean of
  // the samples is the position, which the receding-horizon controller re-solves from.
  for (std::size_t k = 0; k < out.size(); ++k) {
    Marginal& mk = out[k];
    if (mk.cells.size() != 1 || outside[k] != 0) continue;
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
