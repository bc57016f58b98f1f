// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/evader_density.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "marginal_assembly.h"
#include "reach/core/error.h"
#include "reach/core/normal.h"

namespace reach::surveillance {

namespace {

// Normal mass of [a, b) and its first moment, for N(mu, sd^2): E[X; a <= X < b].
struct IntervalMoment {
  double mass, sum;
};
IntervalMoment gaussian_interval(double mu, double sd, double a, double b) {
  const double za = (a - mu) / sd, zb = (b - mu) / sd;
  const double q = normal_interval(za, zb);
  const double pdf = (std::exp(-0.5 * za * za) - std::exp(-0.5 * zb * zb)) / std::sqrt(2 * M_PI);
  return {q, mu * q + sd * pdf};
}

}  // namespace

std::vector<double> heading_step_distribution(const UnicycleModel& m, double bin) {
  const double sd = std::sqrt(m.turn_rate_variance) * m.dt, bound = m.turn_rate_bound * m.dt;
  if (sd == 0) return {1.0};
  // Bins t = -T..T cover [-bound, bound]: (T + 1/2) bin >= bound.
  const auto half = static_cast<Index>(std::max(0.0, std::ceil(bound / bin - 0.5)));
  std::vector<double> p(static_cast<std::size_t>(2 * half + 1));
  double total = 0;
  for (Index t = -half; t <= half; ++t) {
    const double a = std::max(-bound, (static_cast<double>(t) - 0.5) * bin);
    const double b = std::min(bound, (static_cast<double>(t) + 0.5) * bin);
    const double q = normal_interval(a / sd, b / sd);
    p[static_cast<std::size_t>(t + half)] = q;
    total += q;
  }
  for (auto& q : p)
    q /= total;
  return p;
}

namespace {

// What each point mass carries: its mass and the mass-weighted sums of x and y, so that its
// position is the exact mean of what merged into it. Both sums are linear in the mass, so moving
// and turning act on them as on the mass.
enum Channel : std::size_t { kMass, kX, kY, kChannels };

// One step's point masses: entries are ground cells (i, j), unbounded, so mass that leaves the
// arena keeps moving and may come back, as sampled trajectories do. Entry e holds the heading
// bins [heading_lo[e], heading_lo[e] + length[e]) at [offset[e], offset[e] + length[e]) of the
// pooled channel arrays.
struct PointMasses {
  std::vector<std::int64_t> i, j;
  std::vector<Index> heading_lo, length;
  std::vector<std::size_t> offset;
  std::array<std::vector<double>, kChannels> ch;

  std::size_t size() const { return ch[kMass].size(); }
  void clear() {
    i.clear();
    j.clear();
    heading_lo.clear();
    length.clear();
    offset.clear();
    for (auto& c : ch)
      c.clear();
  }
  std::size_t add_entry(std::int64_t ci, std::int64_t cj, Index lo, Index len) {
    i.push_back(ci);
    j.push_back(cj);
    heading_lo.push_back(lo);
    length.push_back(len);
    offset.push_back(size());
    for (auto& c : ch)
      c.resize(c.size() + static_cast<std::size_t>(len), 0.0);
    return offset.back();
  }
};

// The marginal of one step: each point mass's mass in the arena cell of its position.
Marginal marginal_of(const PointMasses& s, const GroundGrid& grid, bool means, Index sub) {
  Marginal mk;
  detail::begin_marginal(mk);
  const Index nx = grid.nx(), ny = grid.ny();
  const double inv_cell = 1.0 / grid.cell;
  // Per arena cell in the bounding box of the entries: mass and position sums.
  std::int64_t i0 = std::numeric_limits<std::int64_t>::max(), j0 = i0, i1 = -i0, j1 = -i0;
  for (std::size_t e = 0; e < s.i.size(); ++e) {
    // Floor division: lattice cells of size cell / sub, unbounded, to arena cells.
    auto arena_cell = [&](std::int64_t c) { return c >= 0 ? c / sub : -((-c + sub - 1) / sub); };
    i0 = std::min(i0, arena_cell(s.i[e]));
    i1 = std::max(i1, arena_cell(s.i[e]));
    j0 = std::min(j0, arena_cell(s.j[e]));
    j1 = std::max(j1, arena_cell(s.j[e]));
  }
  i0 = std::max<std::int64_t>(i0, 0);
  j0 = std::max<std::int64_t>(j0, 0);
  i1 = std::min<std::int64_t>(i1, nx - 1);
  j1 = std::min<std::int64_t>(j1, ny - 1);
  const std::int64_t w = std::max<std::int64_t>(0, i1 - i0 + 1);
  const std::int64_t h = std::max<std::int64_t>(0, j1 - j0 + 1);
  std::vector<double> cell_mass(static_cast<std::size_t>(w * h), 0.0);
  std::vector<Eigen::Vector2d> cell_sum(means ? cell_mass.size() : 0, Eigen::Vector2d::Zero());
  double total = 0, outside = 0;
  Eigen::Vector2d total_sum = Eigen::Vector2d::Zero();
  for (std::size_t at = 0; at < s.size(); ++at) {
    const double q = s.ch[kMass][at];
    if (q == 0) continue;
    const Eigen::Vector2d sum(s.ch[kX][at], s.ch[kY][at]);
    const double x = sum.x() / q, y = sum.y() / q;
    total += q;
    total_sum += sum;
    // The arena's own cell rule (GroundGrid::cell_of): a last partial cell joins its neighbour.
    if (!(x >= grid.x_lo && x <= grid.x_hi && y >= grid.y_lo && y <= grid.y_hi)) {
      outside += q;
      continue;
    }
    const Index ci = std::min(nx - 1, static_cast<Index>((x - grid.x_lo) * inv_cell));
    const Index cj = std::min(ny - 1, static_cast<Index>((y - grid.y_lo) * inv_cell));
    const auto b = static_cast<std::size_t>((cj - j0) * w + (ci - i0));
    cell_mass[b] += q;
    if (means) cell_sum[b] += sum;
  }
  mk.outside = outside;
  mk.mean = total > 0 ? Eigen::Vector2d(total_sum / total) : Eigen::Vector2d::Zero();
  for (std::int64_t bj = 0; bj < h; ++bj)
    for (std::int64_t bi = 0; bi < w; ++bi) {
      const auto b = static_cast<std::size_t>(bj * w + bi);
      if (cell_mass[b] == 0) continue;
      const Index cell = (j0 + bj) * nx + i0 + bi;
      detail::append_cell(mk, cell, cell_mass[b],
                          means ? Eigen::Vector2d(cell_sum[b] / cell_mass[b]) : grid.center(cell));
    }
  return mk;
}

}  // namespace
namespace {

// The density of one evader's (position, heading) as point masses on the lattice (cells of
// cell / subcells) times heading bins, propagated step by step: move, gather, turn.
class DensityPropagator {
 public:
  DensityPropagator(const UnicycleModel& model, const EvaderState& start, const GroundGrid& ground,
                    const DensityOptions& opts)
      : m(model),
        grid(ground),
        options(opts),
        bin(2 * M_PI / static_cast<double>(opts.heading_bins)),
        sub(opts.subcells),
        lattice(ground.cell / static_cast<double>(sub)),
        inv_cell(1.0 / lattice),
        turn(heading_step_distribution(model, bin)),
        taps(turn.size()),
        half(static_cast<Index>(taps / 2)),
        budget_bytes(opts.memory_limit_bytes > 0 ? opts.memory_limit_bytes : 72.0 * (1ull << 27)) {
    // The step of heading bin b: v dt (sin, cos) of its centre. Headings are periodic, so bins b
    // and b + heading_bins share it.
    const Index turn_bins = opts.heading_bins;
    steps.resize(static_cast<std::size_t>(turn_bins));
    for (Index b = 0; b < turn_bins; ++b) {
      const double phi = start.phi + static_cast<double>(b) * bin;
      steps[static_cast<std::size_t>(b)] =
          m.speed * m.dt * Eigen::Vector2d(std::sin(phi), std::cos(phi));
    }
  }

  // k = 0: the start, or its Gaussian discretised per lattice cell and heading bin (8 sd each
  // way), each piece at its exact mean.
  void initial(const EvaderState& start, StartUncertainty start_sd) {
    if (start_sd.position_sd > 0 || start_sd.heading_sd > 0) {
      auto axis = [&](double mu, double sd, double lo) {
        std::vector<std::pair<std::int64_t, IntervalMoment>> cells;
        if (sd == 0) {
          cells.push_back({cell_of(mu, lo), {1.0, mu}});
          return cells;
        }
        for (std::int64_t c = cell_of(mu - 8 * sd, lo); c <= cell_of(mu + 8 * sd, lo); ++c) {
          const double a = lo + static_cast<double>(c) * lattice;
          cells.push_back({c, gaussian_interval(mu, sd, a, a + lattice)});
        }
        return cells;
      };
      const auto xs = axis(start.x, start_sd.position_sd, grid.x_lo);
      const auto ys = axis(start.y, start_sd.position_sd, grid.y_lo);
      // Heading bins t = -H..H around the start's heading.
      std::vector<double> heading{1.0};
      Index heading_half = 0;
      if (start_sd.heading_sd > 0) {
        heading_half = static_cast<Index>(std::ceil(8 * start_sd.heading_sd / bin));
        heading.clear();
        for (Index t = -heading_half; t <= heading_half; ++t)
          heading.push_back(
              normal_interval((static_cast<double>(t) - 0.5) * bin / start_sd.heading_sd,
                              (static_cast<double>(t) + 0.5) * bin / start_sd.heading_sd));
      }
      require_point_masses(static_cast<double>(xs.size() * ys.size() * heading.size()), 0);
      double kept = 0;
      for (const auto& [cj, my] : ys)
        for (const auto& [ci, mx] : xs) {
          if (mx.mass * my.mass == 0) continue;
          const std::size_t off =
              now.add_entry(ci, cj, -heading_half, static_cast<Index>(heading.size()));
          for (std::size_t t = 0; t < heading.size(); ++t) {
            const double q = mx.mass * my.mass * heading[t];
            if (q == 0) continue;
            set(off + t, q, mx.sum / mx.mass, my.sum / my.mass);
            kept += q;
          }
        }
      rep.dropped_mass += std::max(0.0, 1 - kept);
    } else {
      const std::size_t off =
          now.add_entry(cell_of(start.x, grid.x_lo), cell_of(start.y, grid.y_lo), 0, 1);
      set(off, 1.0, start.x, start.y);
    }
  }

  // One step of the evader (k counts steps, for messages).
  void step(Index k) {
    if (!move()) {
      now.clear();
      return;
    }
    gather(k);
    turn_and_trim(k);
    std::swap(now, next);
    rep.peak_point_masses = std::max(rep.peak_point_masses, static_cast<Index>(now.size()));
  }

  Marginal marginal(bool means) const { return marginal_of(now, grid, means, sub); }
  std::size_t size() const { return now.size(); }
  DensityReport rep;

 private:
  // Checked before each allocation, so that a spec asking for too much fails at once (fuzzer
  // finding: 2.4 GB and minutes of work under a build limit of 8 MB). A point mass is three
  // doubles, held up to three times (now, moved, next).
  void require_point_masses(double n, Index k) const {
    REACH_THROW_UNLESS(n * static_cast<double>(kChannels * sizeof(double) * 3) <= budget_bytes,
                       ModelError,
                       "evader density: " << n << " (cell, heading) point masses at step " << k
                                          << ", more than the memory limit allows ("
                                          << budget_bytes / (1 << 20) << " MiB); use fewer "
                                          << "\"heading_bins\" or \"subcells\", or a larger "
                                          << "arena \"cell\"");
  }
  std::int64_t cell_of(double v, double lo) const {
    return static_cast<std::int64_t>(std::floor((v - lo) * inv_cell));
  }
  void set(std::size_t at, double q, double x, double y) {
    now.ch[kMass][at] = q;
    now.ch[kX][at] = q * x;
    now.ch[kY][at] = q * y;
  }
  const Eigen::Vector2d& step_of(Index b) const {
    const Index turn_bins = options.heading_bins;
    return steps[static_cast<std::size_t>(((b % turn_bins) + turn_bins) % turn_bins)];
  }
  std::size_t box_of(std::size_t at) const {
    return static_cast<std::size_t>((target_j[at] - j0) * w + (target_i[at] - i0));
  }

  // 1. Move each point mass by v dt (sin, cos) of its bin's heading: the sums shift by mass
  // times that. False if nothing is left.
  bool move() {
    auto& c = now.ch;
    target_i.assign(now.size(), 0);
    target_j.assign(now.size(), 0);
    i0 = std::numeric_limits<std::int64_t>::max();
    j0 = i0;
    i1 = -i0;
    j1 = -i0;
    for (std::size_t e = 0; e < now.i.size(); ++e)
      for (Index t = 0; t < now.length[e]; ++t) {
        const std::size_t at = now.offset[e] + static_cast<std::size_t>(t);
        const double q = c[kMass][at];
        if (q == 0) continue;
        const auto& d = step_of(now.heading_lo[e] + t);
        c[kX][at] += q * d.x();
        c[kY][at] += q * d.y();
        target_i[at] = cell_of(c[kX][at] / q, grid.x_lo);
        target_j[at] = cell_of(c[kY][at] / q, grid.y_lo);
        i0 = std::min(i0, target_i[at]);
        i1 = std::max(i1, target_i[at]);
        j0 = std::min(j0, target_j[at]);
        j1 = std::max(j1, target_j[at]);
      }
    if (i0 > i1) return false;  // everything was dropped
    return true;
  }

  // 2. Gather the moved point masses per (target cell, heading bin), cells in box order.
  void gather(Index k) {
    const auto& c = now.ch;
    w = i1 - i0 + 1;
    const std::int64_t h = j1 - j0 + 1;
    // Three words per cell of the box (entry, lowest and highest heading bin).
    REACH_THROW_UNLESS(static_cast<double>(w) * static_cast<double>(h) * 24 <= budget_bytes,
                       ModelError,
                       "evader density: the evader spreads over "
                           << static_cast<double>(w) * static_cast<double>(h) << " cells at step "
                           << k << ", more than the memory limit allows; use a larger arena "
                           << "\"cell\"");
    const auto box_cells = static_cast<std::size_t>(w * h);
    box_entry.assign(box_cells, -1);
    box_lo.assign(box_cells, std::numeric_limits<Index>::max());
    box_hi.assign(box_cells, std::numeric_limits<Index>::min());
    for (std::size_t e = 0; e < now.i.size(); ++e)
      for (Index t = 0; t < now.length[e]; ++t) {
        const std::size_t at = now.offset[e] + static_cast<std::size_t>(t);
        if (c[kMass][at] == 0) continue;
        const std::size_t b = box_of(at);
        box_lo[b] = std::min(box_lo[b], now.heading_lo[e] + t);
        box_hi[b] = std::max(box_hi[b], now.heading_lo[e] + t);
      }
    double gathered = 0;
    for (std::size_t b = 0; b < box_cells; ++b)
      if (box_lo[b] <= box_hi[b]) gathered += static_cast<double>(box_hi[b] - box_lo[b] + 1);
    require_point_masses(gathered, k);
    moved.clear();
    for (std::size_t b = 0; b < box_cells; ++b) {
      if (box_lo[b] > box_hi[b]) continue;
      box_entry[b] = static_cast<std::int64_t>(moved.i.size());
      moved.add_entry(i0 + static_cast<std::int64_t>(b) % w, j0 + static_cast<std::int64_t>(b) / w,
                      box_lo[b], box_hi[b] - box_lo[b] + 1);
    }
    for (std::size_t e = 0; e < now.i.size(); ++e)
      for (Index t = 0; t < now.length[e]; ++t) {
        const std::size_t at = now.offset[e] + static_cast<std::size_t>(t);
        if (c[kMass][at] == 0) continue;
        const auto d = static_cast<std::size_t>(box_entry[box_of(at)]);
        const std::size_t to =
            moved.offset[d] + static_cast<std::size_t>(now.heading_lo[e] + t - moved.heading_lo[d]);
        for (std::size_t ch = 0; ch < kChannels; ++ch)
          moved.ch[ch][to] += c[ch][at];
      }
  }

  // 3. Turn: each cell's heading vector convolved with the turn's distribution; then masses
  // below drop_below go, and each cell keeps the range of heading bins that remain.
  void turn_and_trim(Index k) {
    double widened = 0;
    for (std::size_t d = 0; d < moved.i.size(); ++d)
      widened += static_cast<double>(moved.length[d] + 2 * half);
    require_point_masses(widened, k);
    next.clear();
    for (std::size_t d = 0; d < moved.i.size(); ++d) {
      const Index len = moved.length[d] + 2 * half;
      const std::size_t off =
          next.add_entry(moved.i[d], moved.j[d], moved.heading_lo[d] - half, len);
      for (Index t = 0; t < moved.length[d]; ++t) {
        const std::size_t from = moved.offset[d] + static_cast<std::size_t>(t);
        const double q = moved.ch[kMass][from];
        if (q == 0) continue;
        const std::size_t to = off + static_cast<std::size_t>(t);
        for (std::size_t ch = 0; ch < kChannels; ++ch) {
          const double v = moved.ch[ch][from];
          double* dst = next.ch[ch].data() + to;
          for (std::size_t u = 0; u < taps; ++u)
            dst[u] += turn[u] * v;
        }
      }
      auto& mass = next.ch[kMass];
      for (Index t = 0; t < len; ++t) {
        double& q = mass[off + static_cast<std::size_t>(t)];
        if (q < options.drop_below) {
          rep.dropped_mass += q;
          q = 0;
        }
      }
      Index first = 0, last = len - 1;
      while (first <= last && mass[off + static_cast<std::size_t>(first)] == 0)
        ++first;
      while (last >= first && mass[off + static_cast<std::size_t>(last)] == 0)
        --last;
      // Trimmed in place: the entry keeps its storage and loses its empty ends.
      next.offset.back() += static_cast<std::size_t>(first);
      next.heading_lo.back() += first;
      next.length.back() = std::max<Index>(0, last - first + 1);
    }
  }

  const UnicycleModel& m;
  const GroundGrid& grid;
  const DensityOptions& options;
  const double bin;
  const Index sub;
  const double lattice, inv_cell;
  const std::vector<double> turn;
  const std::size_t taps;
  const Index half;
  const double budget_bytes;
  std::vector<Eigen::Vector2d> steps;
  PointMasses now, moved, next;
  // Scratch reused by every step: per point mass its target cell; per cell of the targets'
  // bounding box its entry in `moved` and its range of heading bins.
  std::vector<std::int64_t> target_i, target_j, box_entry;
  std::vector<Index> box_lo, box_hi;
  std::int64_t i0 = 0, j0 = 0, i1 = 0, j1 = 0, w = 0;
};

}  // namespace

std::vector<Marginal> evader_density_marginals(const UnicycleModel& m, const EvaderState& start,
                                               Index horizon, const GroundGrid& grid,
                                               const DensityOptions& options, CellPosition position,
                                               StartUncertainty start_sd, DensityReport* report) {
  m.validate();
  REACH_THROW_UNLESS(grid.nx() >= 1 && grid.ny() >= 1, ModelError,
                     "evader: the ground grid has no cells");
  REACH_THROW_UNLESS(
      options.heading_bins >= 4 && options.heading_bins <= (1 << 20), ModelError,
      "evader density: heading_bins must be in [4, 2^20], got " << options.heading_bins);
  REACH_THROW_UNLESS(options.subcells >= 1 && options.subcells <= 64, ModelError,
                     "evader density: subcells must be in [1, 64], got " << options.subcells);
  REACH_THROW_UNLESS(options.drop_below >= 0 && options.drop_below < 1e-3, ModelError,
                     "evader density: drop_below must be in [0, 1e-3)");
  REACH_THROW_UNLESS(std::isfinite(start.x) && std::isfinite(start.y) && std::isfinite(start.phi),
                     ModelError, "evader density: the start must be finite");
  REACH_THROW_UNLESS(horizon >= 0, ModelError, "evader density: horizon must be >= 0");
  const bool means = position == CellPosition::SampleMean;
  DensityPropagator density(m, start, grid, options);
  density.initial(start, start_sd);
  std::vector<Marginal> out;
  out.reserve(static_cast<std::size_t>(horizon) + 1);
  out.push_back(density.marginal(means));
  density.rep.peak_point_masses = static_cast<Index>(density.size());
  for (Index k = 1; k <= horizon; ++k) {
    density.step(k);
    out.push_back(density.marginal(means));
  }
  detail::pin_exact_positions(out, start, start_sd);
  if (report != nullptr) *report = density.rep;
  return out;
}

}  // namespace reach::surveillance
