// SPDX-License-Identifier: Apache-2.0
#include "reach/model/factored_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iomanip>
#include <random>
#include <sstream>

#include <Eigen/Core>

#include "../core/first_error.h"
#include "axis_distribution.h"
#include "factored_tables.h"
#include "reach/core/error.h"
#include "reach/core/memory.h"
#include "reach/core/threads.h"
#include "reach/model/row_copies.h"

namespace reach {

namespace {

// The factored kernel contracts axis 0 first (the identity order).
std::vector<ContractionStep> level_shapes(const GridModel& model, const Dynamics& f) {
  std::vector<Index> order(static_cast<std::size_t>(model.grid.dimension()));
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = static_cast<Index>(i);
  return contraction_layout(model.grid, f, order);
}

// Cells a factor row spans at most (the noise's support, both ends partly covered).
Index band_estimate(const GridModel& model, const Noise& noise, Index axis) {
  const Axis& ax = model.grid.axis(axis);
  const double span = 2 * separable_support(noise, axis) / ax.step() + 2;
  return static_cast<Index>(std::min<double>(static_cast<double>(ax.size()), std::ceil(span)));
}

bool has_switches_from(const GridModel& model, Index q) {
  return std::any_of(model.switches.begin(), model.switches.end(),
                     [q](const ModeSwitch& s) { return s.from == q; });
}

}  // namespace

std::string FactoredKernel::explain_unsupported(const GridModel& model) {
  if (model.grid.dimension() > 16) return "a factored kernel supports at most 16 axes";
  for (const auto& m : model.modes)
    if (!noise_is_separable(m.noise))
      return "mode '" + m.name +
             "' has noise that is not independent across axes (a full covariance or discrete "
             "points); a factored kernel needs diagonal Gaussian, uniform or product noise";
  return {};
}

FactoredEstimate FactoredKernel::estimate(const GridModel& model) {
  FactoredEstimate e;
  const double actions = static_cast<double>(model.actions.size());
  const double cells = static_cast<double>(model.grid.size());
  double largest = 0;
  for (Index q = 0; q < model.num_modes(); ++q) {
    const ModeModel& mm = model.modes[static_cast<std::size_t>(q)];
    const double targets = has_switches_from(model, q) ? static_cast<double>(model.num_modes()) : 1;
    const auto shapes = level_shapes(model, *mm.dynamics);
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      const ContractionStep& L = shapes[i];
      const double band =
          static_cast<double>(band_estimate(model, mm.noise, static_cast<Index>(i)));
      e.table_bytes +=
          actions * static_cast<double>(L.rows) * (band * 8 + 32);  // lo, len, start, sum
      e.multiply_adds += targets * actions * static_cast<double>(L.src_size) * band *
                         static_cast<double>(L.rem_size);
      largest = std::max(largest, static_cast<double>(L.src_size * L.rem_size));
    }
    if (has_switches_from(model, q))
      e.table_bytes += actions * cells * static_cast<double>(model.num_modes()) * 8;
  }
  e.workspace_bytes = (2 * largest + (model.num_modes() > 1 ? cells : 0)) * 8;
  return e;
}

FactoredKernel::~FactoredKernel() = default;

FactoredKernel::FactoredKernel(GridModel model) : model_(std::move(model)) {
  model_.validate();
  if (auto why = explain_unsupported(model_); !why.empty()) throw ModelError(why);
  const Index d = model_.grid.dimension();
  for (Index q = 0; q < model_.num_modes(); ++q) {
    const ModeModel& mm = model_.modes[static_cast<std::size_t>(q)];
    auto t = std::make_unique<ModeTables>();
    t->mode = q;
    for (ContractionStep& shape : level_shapes(model_, *mm.dynamics)) {
      ModeTables::Level level;
      level.shape = std::move(shape);
      t->levels.push_back(std::move(level));
    }
    for (Index i = 0; i < d; ++i)
      build_level(*t, mm, i);
    const ContractionStep& last = t->levels.back().shape;
    t->indexed_by_cell = static_cast<Index>(last.src.size()) == d;
    t->final_stride = final_strides(last, d);
    if (has_switches_from(model_, q)) build_switch_weights(*t, q);
    modes_.push_back(std::move(t));
  }
  compute_deficit();
}

void FactoredKernel::build_level(ModeTables& t, const ModeModel& mm, Index i) {
  const Grid& grid = model_.grid;
  const Index d = grid.dimension();
  const Index m = model_.actions.size();
  t.levels[static_cast<std::size_t>(i)].per_action.resize(static_cast<std::size_t>(m));
  // Actions in parallel, each thread with its own copy of the dynamics (expressions are not
  // thread-safe); the first error in action order is the one reported, as sequentially, and
  // nothing leaves the parallel region.
  detail::FirstError error;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel num_threads(worker_threads(0)) if (m > 1)
#endif
  {
    std::unique_ptr<Dynamics> f;
    std::vector<Real> x, mean;
    std::vector<detail::Entry> entries;
    error.run(-1, [&] {
      f = mm.dynamics->clone();
      x.resize(static_cast<std::size_t>(d));
      mean.resize(static_cast<std::size_t>(d));
    });
#ifdef REACH_HAVE_OPENMP
#pragma omp for schedule(dynamic)
#endif
    for (ActionId a = 0; a < static_cast<ActionId>(m); ++a)
      error.run(a, [&] { build_table(t, mm, i, a, *f, x, mean, entries); });
  }
  error.rethrow();
}

void FactoredKernel::build_table(ModeTables& t, const ModeModel& mm, Index i, ActionId a,
                                 const Dynamics& f, std::vector<Real>& x, std::vector<Real>& mean,
                                 std::vector<detail::Entry>& entries) const {
  const Grid& grid = model_.grid;
  ModeTables::Level& level = t.levels[static_cast<std::size_t>(i)];
  const ContractionStep& L = level.shape;
  ModeTables::Table& tb = level.per_action[static_cast<std::size_t>(a)];
  const Eigen::VectorXd u = model_.actions.input(a);
  const auto rows = static_cast<std::size_t>(L.rows);
  tb.lo.resize(rows);
  tb.len.resize(rows);
  tb.start.resize(rows + 1, 0);
  // Reserved at the band the estimate counts and trimmed after: a vector grown by doubling
  // holds up to twice its entries, which the memory estimate does not count.
  tb.p.reserve(rows * static_cast<std::size_t>(band_estimate(model_, mm.noise, i)));
  for (Index r = 0; r < L.rows; ++r) {
    const Real mi = factor_mean(mm, L, i, r, a, f, u, x, mean);
    detail::axis_distribution(grid.axis(i), model_.boundaries[static_cast<std::size_t>(i)],
                              mm.noise, i, mi, entries);
    const Index lo = entries.empty() ? 0 : entries.front().first;
    const Index len = entries.empty() ? 0 : entries.back().first - lo + 1;
    tb.lo[static_cast<std::size_t>(r)] = lo;
    tb.len[static_cast<std::size_t>(r)] = len;
    const std::size_t s0 = tb.p.size();
    tb.p.resize(s0 + static_cast<std::size_t>(len), 0.0);
    for (const auto& [cell, p] : entries)
      tb.p[s0 + static_cast<std::size_t>(cell - lo)] = p;
    tb.start[static_cast<std::size_t>(r) + 1] = tb.p.size();
  }
  tb.p.shrink_to_fit();
  tb.sum.resize(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    Real sum = 0;
    for (std::size_t e = tb.start[r]; e < tb.start[r + 1]; ++e)
      sum += tb.p[e];
    tb.sum[r] = sum;
  }
}

Real FactoredKernel::factor_mean(const ModeModel& mm, const ContractionStep& L, Index i, Index r,
                                 ActionId a, const Dynamics& f, const Eigen::VectorXd& u,
                                 std::vector<Real>& x, std::vector<Real>& mean) const {
  // The point: deps coordinates from r (C order over deps), the others any cell (f_i does not
  // vary with them).
  const Grid& grid = model_.grid;
  Index rest = r;
  for (Index j = 0; j < grid.dimension(); ++j)
    x[static_cast<std::size_t>(j)] = grid.axis(j).center(0);
  for (std::size_t k = L.deps.size(); k-- > 0;) {
    const Axis& ax = grid.axis(L.deps[k]);
    x[static_cast<std::size_t>(L.deps[k])] = ax.center(rest % ax.size());
    rest /= ax.size();
  }
  f.apply(x.data(), u.data(), mean.data());
  const Real mi = mean[static_cast<std::size_t>(i)];
  if (!std::isfinite(mi)) {
    std::ostringstream at;
    at << "(";
    for (std::size_t k = 0; k < L.deps.size(); ++k)
      at << (k ? ", " : "") << grid.axis(L.deps[k]).name() << " = " << std::setprecision(6)
         << x[static_cast<std::size_t>(L.deps[k])];
    at << ")";
    throw ModelError("dynamics of mode '" + mm.name + "' give a non-finite " + grid.axis(i).name() +
                     "' at " + at.str() + " under action '" + model_.actions.label(a) + "'");
  }
  return mi;
}

void FactoredKernel::build_switch_weights(ModeTables& t, Index q) {
  const Grid& grid = model_.grid;
  const Index Q = model_.num_modes();
  const Index m = model_.actions.size();
  std::vector<Real> x(static_cast<std::size_t>(grid.dimension()));
  t.weights.resize(static_cast<std::size_t>(m));
  for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
    const Eigen::VectorXd u = model_.actions.input(a);
    auto& w = t.weights[static_cast<std::size_t>(a)];
    w.resize(static_cast<std::size_t>(grid.size() * Q));
    for (Index c = 0; c < grid.size(); ++c) {
      grid.center(c, x);
      model_.switching_probabilities(q, x.data(), u.data(),
                                     w.data() + static_cast<std::size_t>(c * Q));
    }
  }
}

void FactoredKernel::compute_deficit() {
  // Row (x, a) sums to prod_i (sum of its axis-i factor row); mode switching redistributes
  // that mass among the modes without changing it (the switching probabilities sum to 1).
  // Rows in state order, then action order: the same worst row as the matrix's validation.
  const Grid& grid = model_.grid;
  const Index d = grid.dimension(), cells = grid.size();
  const auto m = static_cast<ActionId>(num_actions());
  std::vector<Index> idx(static_cast<std::size_t>(d));
  for (Index q = 0; q < model_.num_modes(); ++q) {
    const ModeTables& t = *modes_[static_cast<std::size_t>(q)];
    // Per step: the stride of each axis into that step's factor rows (0 if f_i ignores it).
    std::vector<std::vector<Index>> stride(static_cast<std::size_t>(d),
                                           std::vector<Index>(static_cast<std::size_t>(d), 0));
    for (Index i = 0; i < d; ++i) {
      const auto& deps = t.levels[static_cast<std::size_t>(i)].shape.deps;
      Index st = 1;
      for (std::size_t k = deps.size(); k-- > 0;) {
        stride[static_cast<std::size_t>(i)][static_cast<std::size_t>(deps[k])] = st;
        st *= grid.axis(deps[k]).size();
      }
    }
    std::fill(idx.begin(), idx.end(), 0);
    for (Index c = 0; c < cells; ++c) {
      for (ActionId a = 0; a < m; ++a) {
        Real sum = 1;
        for (Index i = 0; i < d; ++i) {
          Index r = 0;
          for (Index j = 0; j < d; ++j)
            r += idx[static_cast<std::size_t>(j)] *
                 stride[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
          sum *= t.levels[static_cast<std::size_t>(i)]
                     .per_action[static_cast<std::size_t>(a)]
                     .sum[static_cast<std::size_t>(r)];
        }
        const Real deficit = 1 - sum;
        if (deficit > kRowSumTolerance) ++deficit_.rows_with_deficit;
        if (deficit > deficit_.max_row_deficit) {
          deficit_.max_row_deficit = deficit;
          deficit_.worst_row = model_.state_index(q, c) * num_actions() + a;
        }
      }
      for (Index j = d; j-- > 0;) {  // next cell, C order
        if (++idx[static_cast<std::size_t>(j)] < grid.axis(j).size()) break;
        idx[static_cast<std::size_t>(j)] = 0;
      }
    }
  }
}

double FactoredKernel::table_bytes() const {
  double bytes = 0;
  for (const auto& t : modes_) {
    for (const auto& level : t->levels)
      for (const auto& tb : level.per_action)
        bytes += static_cast<double>(tb.p.size()) * 8 + static_cast<double>(tb.lo.size()) * 32;
    for (const auto& w : t->weights)
      bytes += static_cast<double>(w.size()) * 8;
  }
  return bytes;
}

double FactoredKernel::multiply_adds_per_sweep() const {
  double total = 0;
  for (const auto& t : modes_) {
    const double targets = t->weights.empty() ? 1 : static_cast<double>(model_.num_modes());
    for (const auto& level : t->levels) {
      const ContractionStep& L = level.shape;
      for (const auto& tb : level.per_action) {
        // Each src entry applies its row's band: mean band x src entries x rest.
        const double band = static_cast<double>(tb.p.size()) / static_cast<double>(L.rows);
        total += targets * static_cast<double>(L.src_size) * band * static_cast<double>(L.rem_size);
      }
    }
  }
  return total;
}

std::unique_ptr<OperatorWorkspace> FactoredKernel::make_workspace() const {
  Index largest = 0;
  for (const auto& t : modes_)
    for (const auto& level : t->levels)
      largest = std::max(largest, level.shape.src_size * level.shape.rem_size);
  auto w = std::make_unique<Workspace>();
  w->ping.resize(static_cast<std::size_t>(largest));
  w->pong.resize(static_cast<std::size_t>(largest));
  if (model_.num_modes() > 1) w->mode_part.resize(static_cast<std::size_t>(model_.grid.size()));
  w->h.resize(static_cast<std::size_t>(num_states()));
  return w;
}

void FactoredKernel::spatial(const ModeTables& t, ActionId a, const Real* v, Real* out,
                             Workspace& work, int threads) const {
  const Index d = model_.grid.dimension();
  const Real* in = v;
  for (Index i = 0; i < d; ++i) {
    const ModeTables::Level& level = t.levels[static_cast<std::size_t>(i)];
    const ContractionStep& L = level.shape;
    const ModeTables::Table& tb = level.per_action[static_cast<std::size_t>(a)];
    const bool last = i == d - 1;
    Real* dst = last && t.indexed_by_cell ? out : (i % 2 == 0 ? work.ping : work.pong).data();
    const Index n_i = model_.grid.axis(i).size();
    const Index R = L.rem_size;
    // Chunks of consecutive src entries; within one an odometer keeps the multi-index.
    constexpr Index kChunk = 512;
    const Index chunks = (L.src_size + kChunk - 1) / kChunk;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(worker_threads(threads)) if (chunks > 1)
#endif
    for (Index chunk = 0; chunk < chunks; ++chunk) {
      const Index s_begin = chunk * kChunk, s_end = std::min(L.src_size, s_begin + kChunk);
      StepOdometer at(L, s_begin);
      for (Index s = s_begin; s < s_end; ++s, at.advance()) {
        const auto row = static_cast<std::size_t>(at.row());
        const Index lo = tb.lo[row];
        const Index len = tb.len[row];
        const Real* p = tb.p.data() + tb.start[row];
        const Real* base = in + (at.parent() * n_i + lo) * R;
        if (R == 1) {
          Real sum = 0;
          for (Index k = 0; k < len; ++k)
            sum += p[k] * base[k];
          dst[s] = sum;
        } else {
          Eigen::Map<const Eigen::MatrixXd> M(base, R, len);
          Eigen::Map<const Eigen::VectorXd> pv(p, len);
          Eigen::Map<Eigen::VectorXd>(dst + s * R, R).noalias() = M * pv;
        }
      }
    }
    in = dst;
  }
  // f ignores some axes entirely: every cell reads the entry of its src coordinates.
  if (!t.indexed_by_cell) broadcast_to_cells(model_.grid, t.final_stride, in, out);
}

void FactoredKernel::expectation(ActionId a, const Real* v, Real* out, OperatorWorkspace* scratch,
                                 int threads) const {
  REACH_THROW_UNLESS(dynamic_cast<Workspace*>(scratch) != nullptr, ModelError,
                     "factored kernel: expectation needs the workspace of make_workspace()");
  Workspace& work = *static_cast<Workspace*>(scratch);
  const Index cells = model_.grid.size();
  const Index Q = model_.num_modes();
  for (Index q = 0; q < Q; ++q) {
    const ModeTables& t = *modes_[static_cast<std::size_t>(q)];
    Real* o = out + q * cells;
    if (t.weights.empty()) {
      // No switch leaves q: the mode stays with probability 1.
      spatial(t, a, v + q * cells, o, work, threads);
      continue;
    }
    const auto& w = t.weights[static_cast<std::size_t>(a)];
    std::fill(o, o + cells, 0.0);
    for (Index to = 0; to < Q; ++to) {
      bool any = false;
      for (Index c = 0; c < cells && !any; ++c)
        any = w[static_cast<std::size_t>(c * Q + to)] != 0;
      if (!any) continue;
      spatial(t, a, v + to * cells, work.mode_part.data(), work, threads);
      for (Index c = 0; c < cells; ++c)
        o[c] +=
            w[static_cast<std::size_t>(c * Q + to)] * work.mode_part[static_cast<std::size_t>(c)];
    }
  }
}

double FactoredKernel::computed_row_nonzeros() const {
  const Grid& grid = model_.grid;
  const Index d = grid.dimension(), cells = grid.size(), m = num_actions(), Q = model_.num_modes();
  const Index rows = num_states() * m;
  constexpr Index kSample = Index{1} << 16;
  const bool all = rows <= kSample;
  std::mt19937_64 rng(20261222);
  std::uniform_int_distribution<Index> pick(0, std::max<Index>(rows - 1, 0));
  double total = 0;
  Index idx[16];
  for (Index k = 0; k < (all ? rows : kSample); ++k) {
    const Index r = all ? k : pick(rng);
    const Index x = r / m, c = x % cells;
    const auto a = static_cast<std::size_t>(r % m);
    const ModeTables& t = *modes_[static_cast<std::size_t>(x / cells)];
    Index rest = c;
    for (Index j = d; j-- > 0;) {
      idx[j] = rest % grid.axis(j).size();
      rest /= grid.axis(j).size();
    }
    double len = 1;
    for (Index i = 0; i < d; ++i)
      len *= static_cast<double>(t.levels[static_cast<std::size_t>(i)]
                                     .per_action[a]
                                     .len[static_cast<std::size_t>(factor_row(t, i, idx))]);
    double targets = 1;
    if (!t.weights.empty()) {
      targets = 0;
      for (Index to = 0; to < Q; ++to)
        targets += t.weights[a][static_cast<std::size_t>(c * Q + to)] > 0;
    }
    total += len * targets;
  }
  return all ? total : 1.1 * total / static_cast<double>(kSample) * static_cast<double>(rows);
}

double computed_rows_bytes(const KernelOperator& kernel) {
  const double rows = static_cast<double>(kernel.row_groups().num_rows());
  if (const TransitionKernel* k = kernel.explicit_rows())
    return static_cast<double>(k->num_nonzeros()) * 12 + rows * 12;
  if (const auto* f = dynamic_cast<const FactoredKernel*>(&kernel))
    return f->computed_row_nonzeros() * 12 + rows * 12;
  return kernel.materialized_bytes();
}

void refuse_above_memory_limit(double bytes, const std::string& what, double limit) {
  const MemoryBudget budget = memory_limit(limit);
  if (bytes <= budget.bytes) return;
  std::ostringstream msg;
  msg << std::setprecision(3) << what << " needs about " << bytes / (1 << 30)
      << " GiB, more than the " << describe_memory_limit(budget);
  throw ModelError(msg.str());
}

double FactoredKernel::materialized_bytes() const {
  const NonzeroEstimate nz = estimate_nonzeros(model_);
  return nz.nonzeros * 12 + nz.rows * 12;
}

GridKernel FactoredKernel::build_matrix() const {
  return build_grid_kernel(model_);
}

std::shared_ptr<const TransitionKernel> FactoredKernel::materialize(double memory_limit) const {
  // The matrix a factored kernel stands for can be far larger than memory: refuse first.
  const double bytes = materialized_bytes();
  const MemoryBudget limit = reach::memory_limit(memory_limit);
  REACH_THROW_UNLESS(bytes <= limit.bytes, ModelError,
                     materialize_refusal(*this, bytes, limit.bytes)
                         << " (limited by " << limit.source << ")");
  return build_matrix().kernel;
}

}  // namespace reach
