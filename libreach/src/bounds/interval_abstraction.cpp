// SPDX-License-Identifier: Apache-2.0
// The interval abstraction's tables: the contraction order, each step's layout and its factor
// rows (the dynamics bounded over each combination of cells the axis depends on), and the
// switching bounds.
#include "reach/bounds/interval_abstraction.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <numeric>
#include <sstream>

#include "../core/first_error.h"
#include "interval_tables.h"
#include "reach/core/error.h"
#include "reach/core/threads.h"

namespace reach {

namespace {

using Clock = std::chrono::steady_clock;

// The work of a contraction order: each step sorts its columns and walks one O-maximisation
// per output entry over about a band of cells.
double order_cost(const GridModel& model, const std::vector<Index>& order) {
  double cost = 0;
  for (const auto& mode : model.modes) {
    for (const ContractionStep& L : contraction_layout(model.grid, *mode.dynamics, order)) {
      const Axis& ax = model.grid.axis(L.axis);
      const double n = static_cast<double>(L.cells);
      const double band =
          std::min(n, 2 * interval_support(mode.noise, L.axis) / ax.step() + 3) + n / 8;
      const double columns = static_cast<double>(L.parent_size * L.rem_size);
      cost += static_cast<double>(L.src_size * L.rem_size) * band + columns * n * std::log2(n + 1);
    }
  }
  return cost;
}

std::vector<Index> cheapest_order(const GridModel& model) {
  std::vector<Index> order(static_cast<std::size_t>(model.grid.dimension()));
  std::iota(order.begin(), order.end(), 0);
  if (order.size() > 7) return order;  // 8! orders and more: keep the natural one
  std::vector<Index> best = order;
  double best_cost = order_cost(model, order);
  while (std::next_permutation(order.begin(), order.end()))
    if (const double c = order_cost(model, order); c < best_cost) best_cost = c, best = order;
  return best;
}

// The box of the cells whose combination is factor row r of step L (the other axes at cell 0,
// which f_axis does not depend on).
void row_box(const Grid& grid, const ContractionStep& L, Index r, std::vector<Real>& lo,
             std::vector<Real>& hi) {
  for (Index j = 0; j < grid.dimension(); ++j) {
    const Axis& ax = grid.axis(j);
    lo[static_cast<std::size_t>(j)] = ax.domain_lo();
    hi[static_cast<std::size_t>(j)] = ax.domain_lo() + ax.step();
  }
  for (std::size_t k = L.deps.size(); k-- > 0;) {
    const Axis& ax = grid.axis(L.deps[k]);
    const Index c = r % ax.size();
    r /= ax.size();
    lo[static_cast<std::size_t>(L.deps[k])] = ax.domain_lo() + static_cast<Real>(c) * ax.step();
    hi[static_cast<std::size_t>(L.deps[k])] = ax.domain_lo() + static_cast<Real>(c + 1) * ax.step();
  }
}

std::string describe_box(const Grid& grid, const std::vector<Index>& axes,
                         const std::vector<Real>& lo, const std::vector<Real>& hi) {
  std::ostringstream s;
  s << std::setprecision(6);
  for (std::size_t k = 0; k < axes.size(); ++k)
    s << (k ? " x " : "") << grid.axis(axes[k]).name() << " in ["
      << lo[static_cast<std::size_t>(axes[k])] << ", " << hi[static_cast<std::size_t>(axes[k])]
      << "]";
  return s.str();
}

void append_row(detail::IntervalTable& tb, const IntervalFactor& f) {
  tb.first.push_back(f.first);
  tb.len.push_back(f.size());
  tb.lo.insert(tb.lo.end(), f.lo.begin(), f.lo.end());
  tb.hi.insert(tb.hi.end(), f.hi.begin(), f.hi.end());
  tb.start.push_back(tb.lo.size());
  tb.out_lo.push_back(f.out_lo);
  tb.out_hi.push_back(f.out_hi);
  tb.rest.push_back(f.rest);
  tb.lower_mass.push_back(f.lower_mass());
  tb.margin.push_back(detail::o_margin(f.size(), f.upper_mass()));
}

}  // namespace

std::string IntervalAbstraction::explain_unsupported(const GridModel& model) {
  if (model.grid.dimension() > 16) return "the interval abstraction supports at most 16 axes";
  const Grid& grid = model.grid;
  const auto d = static_cast<std::size_t>(grid.dimension());
  std::vector<Real> lo(d), hi(d), mlo(d), mhi(d);
  for (std::size_t j = 0; j < d; ++j) {
    lo[j] = grid.axis(static_cast<Index>(j)).domain_lo();
    hi[j] = lo[j] + grid.axis(static_cast<Index>(j)).step();
  }
  const Eigen::VectorXd u = model.actions.input(0);
  for (Index q = 0; q < model.num_modes(); ++q) {
    const ModeModel& mm = model.modes[static_cast<std::size_t>(q)];
    const std::string mode = "mode '" + mm.name + "': ";
    for (Index i = 0; i < grid.dimension(); ++i)
      if (auto why = explain_no_interval_factor(mm.noise, i, grid.dimension()); !why.empty())
        return mode + why;
    try {
      if (!mm.dynamics->bounds(lo.data(), hi.data(), u.data(), mlo.data(), mhi.data()))
        return mode +
               "these dynamics cannot bound themselves over a cell (a plugin's dynamics need "
               "Dynamics::bounds for a bounds solve)";
      std::vector<Real> wlo(static_cast<std::size_t>(model.num_modes())), whi(wlo);
      model.switching_bounds(q, lo.data(), hi.data(), u.data(), wlo.data(), whi.data());
    } catch (const UnsupportedError& e) {
      return mode + e.what();
    }
  }
  return {};
}

double IntervalAbstraction::estimate_bytes(const GridModel& model) {
  double bytes = 0;
  std::vector<Index> order(static_cast<std::size_t>(model.grid.dimension()));
  std::iota(order.begin(), order.end(), 0);
  const double actions = static_cast<double>(model.actions.size());
  for (const auto& mode : model.modes)
    for (const ContractionStep& L : contraction_layout(model.grid, *mode.dynamics, order)) {
      const double band = std::min<double>(
          static_cast<double>(L.cells),
          2 * interval_support(mode.noise, L.axis) / model.grid.axis(L.axis).step() + 4);
      bytes += actions * static_cast<double>(L.rows) * (band * 16 + 72);
    }
  if (!model.switches.empty())
    bytes += 2 * actions * static_cast<double>(model.grid.size() * model.num_modes()) * 8;
  return bytes;
}

std::shared_ptr<const IntervalAbstraction> IntervalAbstraction::build(GridModel model,
                                                                      IntervalOptions options) {
  return std::shared_ptr<const IntervalAbstraction>(
      new IntervalAbstraction(std::move(model), std::move(options)));
}

IntervalAbstraction::~IntervalAbstraction() = default;

IntervalAbstraction::IntervalAbstraction(GridModel model, IntervalOptions options)
    : model_(std::move(model)), options_(std::move(options)) {
  const auto t0 = Clock::now();
  model_.validate();
  if (auto why = explain_unsupported(model_); !why.empty()) throw UnsupportedError(why);
  std::vector<Index> order = options_.order;
  if (order.empty()) order = cheapest_order(model_);
  std::vector<Index> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k)
    REACH_THROW_UNLESS(sorted.size() == static_cast<std::size_t>(model_.grid.dimension()) &&
                           sorted[k] == static_cast<Index>(k),
                       ModelError,
                       "interval abstraction: the contraction order is not a "
                       "permutation of the axes");
  options_.order = order;
  report_.order = order;
  report_.truncation = options_.truncation;
  for (Index q = 0; q < model_.num_modes(); ++q)
    build_mode(q);
  report_.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
}

void IntervalAbstraction::build_mode(Index q) {
  const ModeModel& mm = model_.modes[static_cast<std::size_t>(q)];
  const Grid& grid = model_.grid;
  const Index d = grid.dimension();
  auto t = std::make_unique<detail::IntervalModeTables>();
  for (ContractionStep& shape : contraction_layout(model_.grid, *mm.dynamics, options_.order)) {
    detail::IntervalLevel level;
    level.shape = std::move(shape);
    t->levels.push_back(std::move(level));
  }
  for (std::size_t k = 0; k < t->levels.size(); ++k)
    build_level(*t, q, k);
  const ContractionStep& last = t->levels.back().shape;
  t->indexed_by_cell = static_cast<Index>(last.src.size()) == d;
  t->final_stride = final_strides(last, d);
  if (std::any_of(model_.switches.begin(), model_.switches.end(),
                  [q](const ModeSwitch& s) { return s.from == q; })) {
    const Index Q = model_.num_modes(), m = model_.actions.size();
    std::vector<Real> lo(static_cast<std::size_t>(d)), hi(lo);
    t->w_lo.resize(static_cast<std::size_t>(m));
    t->w_hi.resize(static_cast<std::size_t>(m));
    for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
      const Eigen::VectorXd u = model_.actions.input(a);
      auto& wl = t->w_lo[a];
      auto& wh = t->w_hi[a];
      wl.resize(static_cast<std::size_t>(grid.size() * Q));
      wh.resize(wl.size());
      for (Index c = 0; c < grid.size(); ++c) {
        Index rest = c;
        for (Index j = d; j-- > 0;) {
          const Axis& ax = grid.axis(j);
          const Index i = rest % ax.size();
          rest /= ax.size();
          lo[static_cast<std::size_t>(j)] = ax.domain_lo() + static_cast<Real>(i) * ax.step();
          hi[static_cast<std::size_t>(j)] = ax.domain_lo() + static_cast<Real>(i + 1) * ax.step();
        }
        model_.switching_bounds(q, lo.data(), hi.data(), u.data(),
                                wl.data() + static_cast<std::size_t>(c * Q),
                                wh.data() + static_cast<std::size_t>(c * Q));
      }
      report_.table_bytes += 2 * static_cast<double>(wl.size()) * 8;
    }
  }
  modes_.push_back(std::move(t));
}

void IntervalAbstraction::build_level(detail::IntervalModeTables& t, Index q, std::size_t k) {
  const ModeModel& mm = model_.modes[static_cast<std::size_t>(q)];
  const Grid& grid = model_.grid;
  const auto d = static_cast<std::size_t>(grid.dimension());
  const Index m = model_.actions.size();
  detail::IntervalLevel& level = t.levels[k];
  const ContractionStep& L = level.shape;
  level.per_action.resize(static_cast<std::size_t>(m));
  // Actions in parallel, each thread with its own copy of the dynamics (expressions are not
  // thread-safe); the first error in action order is the one reported.
  // Nothing may leave the OpenMP region, and one exception is kept, not one per action (issue
  // 30: 100 000 kept bad_allocs exhausted the emergency pool, and std::terminate followed).
  detail::FirstError error;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel num_threads(worker_threads(options_.threads)) if (m > 1)
#endif
  {
    std::unique_ptr<Dynamics> f;
    std::vector<Real> lo, hi, mlo, mhi;
    IntervalFactor factor;
    error.run(-1, [&] {
      f = mm.dynamics->clone();
      for (auto* v : {&lo, &hi, &mlo, &mhi})
        v->resize(d);
    });
#ifdef REACH_HAVE_OPENMP
#pragma omp for schedule(dynamic)
#endif
    for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
      error.run(a, [&] {
        const Eigen::VectorXd u = model_.actions.input(a);
        detail::IntervalTable& tb = level.per_action[a];
        // Room for the rows up front: the band is about the noise's support plus a cell or two.
        const auto rows = static_cast<std::size_t>(L.rows);
        const double band = 2 * interval_support(mm.noise, L.axis) / grid.axis(L.axis).step() + 4;
        const auto entries = static_cast<std::size_t>(
            std::min<double>(static_cast<double>(L.cells), band) * static_cast<double>(rows));
        tb.lo.reserve(entries);
        tb.hi.reserve(entries);
        for (auto* v : {&tb.out_lo, &tb.out_hi, &tb.rest, &tb.lower_mass, &tb.margin})
          v->reserve(rows);
        tb.first.reserve(rows);
        tb.len.reserve(rows);
        tb.start.reserve(rows + 1);
        tb.start.push_back(0);
        for (Index r = 0; r < L.rows; ++r) {
          row_box(grid, L, r, lo, hi);
          f->bounds(lo.data(), hi.data(), u.data(), mlo.data(), mhi.data());
          const auto i = static_cast<std::size_t>(L.axis);
          REACH_THROW_UNLESS(std::isfinite(mlo[i]) && std::isfinite(mhi[i]), ModelError,
                             "dynamics of mode '" << mm.name << "' have no finite bound of "
                                                  << grid.axis(L.axis).name() << "' over "
                                                  << describe_box(grid, L.deps, lo, hi)
                                                  << " under action '" << model_.actions.label(a)
                                                  << "'");
          interval_factor(grid.axis(L.axis), model_.boundaries[i], mm.noise, L.axis, mlo[i], mhi[i],
                          options_.truncation, factor);
          append_row(tb, factor);
        }
      });
    }
  }
  error.rethrow();
  for (const detail::IntervalTable& tb : level.per_action) {
    report_.table_bytes +=
        static_cast<double>(tb.lo.size()) * 16 + static_cast<double>(tb.first.size()) * 8 * 8;
    for (std::size_t r = 0; r < tb.rest.size(); ++r) {
      report_.largest_rest = std::max(report_.largest_rest, tb.rest[r]);
      report_.largest_row_margin = std::max(report_.largest_row_margin, tb.margin[r]);
    }
    report_.walks_per_sweep += static_cast<double>(L.src_size * L.rem_size);
  }
}

IntervalFactor IntervalAbstraction::factor(Index state, ActionId action, Index axis) const {
  const Grid& grid = model_.grid;
  const Index q = model_.mode_of(state), c = model_.cell_of_state(state);
  const auto& t = *modes_[static_cast<std::size_t>(q)];
  Index idx[16];
  Index rest = c;
  for (Index j = grid.dimension(); j-- > 0;) {
    idx[j] = rest % grid.axis(j).size();
    rest /= grid.axis(j).size();
  }
  for (const auto& level : t.levels) {
    if (level.shape.axis != axis) continue;
    Index r = 0;
    for (Index j : level.shape.deps)
      r = r * grid.axis(j).size() + idx[j];
    const auto& tb = level.per_action[action];
    const auto ru = static_cast<std::size_t>(r);
    IntervalFactor f;
    f.first = tb.first[ru];
    f.lo.assign(tb.lo.begin() + static_cast<std::ptrdiff_t>(tb.start[ru]),
                tb.lo.begin() + static_cast<std::ptrdiff_t>(tb.start[ru + 1]));
    f.hi.assign(tb.hi.begin() + static_cast<std::ptrdiff_t>(tb.start[ru]),
                tb.hi.begin() + static_cast<std::ptrdiff_t>(tb.start[ru + 1]));
    f.out_lo = tb.out_lo[ru];
    f.out_hi = tb.out_hi[ru];
    f.rest = tb.rest[ru];
    return f;
  }
  throw ModelError("interval abstraction: no axis " + std::to_string(axis));
}

void IntervalAbstraction::switch_bounds(Index state, ActionId action, Real* lo, Real* hi) const {
  const Index Q = model_.num_modes(), q = model_.mode_of(state), c = model_.cell_of_state(state);
  const auto& t = *modes_[static_cast<std::size_t>(q)];
  for (Index to = 0; to < Q; ++to) {
    if (t.w_lo.empty()) {
      lo[to] = hi[to] = to == q ? 1.0 : 0.0;
    } else {
      lo[to] = t.w_lo[action][static_cast<std::size_t>(c * Q + to)];
      hi[to] = t.w_hi[action][static_cast<std::size_t>(c * Q + to)];
    }
  }
}

}  // namespace reach
