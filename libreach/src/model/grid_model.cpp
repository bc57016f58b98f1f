// SPDX-License-Identifier: Apache-2.0
#include "reach/model/grid_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <iomanip>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <sstream>
#include <tuple>

#include "axis_distribution.h"
#include "axis_list_table.h"
#include "reach/core/error.h"
#include "reach/core/threads.h"
#include "reach/model/kernel_builder.h"
#include "spatial_distribution.h"
#include "wide_rows.h"

namespace reach {

namespace {

using detail::Entry;
using detail::SpatialDistribution;

std::string describe_point(const Grid& grid, const Real* x) {
  std::ostringstream s;
  s << "(";
  for (Index j = 0; j < grid.dimension(); ++j)
    s << (j ? ", " : "") << grid.axis(j).name() << " = " << std::setprecision(6) << x[j];
  s << ")";
  return s.str();
}

}  // namespace

void GridModel::validate() const {
  const Index d = grid.dimension();
  REACH_THROW_UNLESS(static_cast<Index>(boundaries.size()) == d, ModelError,
                     "grid model: " << boundaries.size() << " boundaries for " << d << " axes");
  REACH_THROW_UNLESS(!modes.empty(), ModelError, "grid model: at least one mode is required");
  REACH_THROW_UNLESS(truncation >= 0 && truncation < 1, ModelError,
                     "grid model: truncation must be in [0, 1), got " << truncation);
  for (const auto& mode : modes) {
    REACH_THROW_UNLESS(mode.dynamics != nullptr, ModelError,
                       "grid model: mode '" << mode.name << "' has no dynamics");
    REACH_THROW_UNLESS(mode.dynamics->state_dimension() == d, ModelError,
                       "grid model: mode '" << mode.name << "' dynamics act on "
                                            << mode.dynamics->state_dimension()
                                            << " axes, the grid has " << d);
    REACH_THROW_UNLESS(mode.dynamics->input_dimension() == actions.input_dimension(), ModelError,
                       "grid model: mode '"
                           << mode.name << "' dynamics take " << mode.dynamics->input_dimension()
                           << " inputs, the actions have " << actions.input_dimension());
    validate_noise(mode.noise, d);
    for (Index j = 0; j < d; ++j)
      REACH_THROW_UNLESS(boundaries[static_cast<std::size_t>(j)] != Boundary::Periodic ||
                             noise_is_separable(mode.noise) ||
                             std::holds_alternative<DiscreteNoise>(mode.noise),
                         ModelError,
                         "grid model: periodic axis '" << grid.axis(j).name()
                                                       << "' needs diagonal Gaussian, uniform or "
                                                          "discrete noise");
  }
  for (const auto& s : switches)
    REACH_THROW_UNLESS(
        s.from >= 0 && s.from < num_modes() && s.to >= 0 && s.to < num_modes() && s.from != s.to,
        ModelError, "grid model: invalid mode switch " << s.from << " -> " << s.to);
}

void GridModel::switching_probabilities(Index mode, const Real* x, const Real* u, Real* out) const {
  const Index q = num_modes();
  for (Index i = 0; i < q; ++i)
    out[i] = 0;
  Real away = 0;
  std::vector<Real> vars;
  for (const auto& s : switches) {
    if (s.from != mode) continue;
    Real p;
    if (const auto* c = std::get_if<Real>(&s.probability)) {
      p = *c;
    } else {
      const auto& e = std::get<std::shared_ptr<const Expression>>(s.probability);
      if (vars.empty()) {
        vars.assign(x, x + grid.dimension());
        vars.insert(vars.end(), u, u + actions.input_dimension());
      }
      p = e->evaluate(vars);
    }
    REACH_THROW_UNLESS(p >= 0 && p <= 1, ModelError,
                       "mode switch '" << modes[static_cast<std::size_t>(mode)].name << "' -> '"
                                       << modes[static_cast<std::size_t>(s.to)].name
                                       << "': probability " << p << " at "
                                       << describe_point(grid, x) << " is not in [0, 1]");
    out[s.to] += p;
    away += p;
  }
  REACH_THROW_UNLESS(away <= 1 + 1e-12, ModelError,
                     "mode '" << modes[static_cast<std::size_t>(mode)].name
                              << "': switching probabilities sum to " << away << " at "
                              << describe_point(grid, x) << ", more than 1");
  out[mode] = std::max<Real>(0, 1 - away);
}

void GridModel::switching_bounds(Index mode, const Real* lo, const Real* hi, const Real* u,
                                 Real* out_lo, Real* out_hi) const {
  const Index q = num_modes();
  std::fill(out_lo, out_lo + q, 0.0);
  std::fill(out_hi, out_hi + q, 0.0);
  // Sums are widened by one part in 2^50 each way: far more than their rounding error.
  constexpr Real slack = 0x1p-50;
  Real away_lo = 0, away_hi = 0;
  std::vector<Real> vlo, vhi;
  for (const auto& s : switches) {
    if (s.from != mode) continue;
    Real a, b;
    if (const auto* c = std::get_if<Real>(&s.probability)) {
      a = b = *c;
    } else {
      if (vlo.empty()) {
        vlo.assign(lo, lo + grid.dimension());
        vhi.assign(hi, hi + grid.dimension());
        vlo.insert(vlo.end(), u, u + actions.input_dimension());
        vhi.insert(vhi.end(), u, u + actions.input_dimension());
      }
      std::tie(a, b) = std::get<std::shared_ptr<const Expression>>(s.probability)->bounds(vlo, vhi);
    }
    a = std::clamp<Real>(a, 0, 1);
    b = std::clamp<Real>(b, 0, 1);
    out_lo[s.to] += a;
    out_hi[s.to] += b;
    away_lo += a;
    away_hi += b;
  }
  for (Index i = 0; i < q; ++i) {
    out_lo[i] = std::max<Real>(0, out_lo[i] * (1 - slack));
    out_hi[i] = std::min<Real>(1, out_hi[i] * (1 + slack));
  }
  out_lo[mode] = std::max<Real>(0, 1 - away_hi * (1 + slack) - slack);
  out_hi[mode] = std::clamp<Real>(1 - away_lo * (1 - slack) + slack, 0, 1);
}

bool GridModel::apply_boundaries(Real* x) const {
  for (Index j = 0; j < grid.dimension(); ++j) {
    const Axis& ax = grid.axis(j);
    switch (boundaries[static_cast<std::size_t>(j)]) {
      case Boundary::Absorb:
        if (ax.cell_of(x[j]) < 0) return false;
        break;
      case Boundary::Saturate:
        x[j] = std::clamp(x[j], ax.bound_lo(), ax.bound_hi());
        break;
      case Boundary::Periodic: {
        const Real L = ax.domain_hi() - ax.domain_lo();
        x[j] = ax.domain_lo() + std::fmod(std::fmod(x[j] - ax.domain_lo(), L) + L, L);
        break;
      }
    }
  }
  return true;
}

Index GridModel::locate(const Real* x) const {
  Index index = 0;
  for (Index j = 0; j < grid.dimension(); ++j) {
    const Axis& ax = grid.axis(j);
    Index i = ax.cell_of(x[j]);
    if (i < 0) {
      if (boundaries[static_cast<std::size_t>(j)] == Boundary::Absorb) return -1;
      i = x[j] < ax.domain_lo() ? 0 : ax.size() - 1;
    }
    index += i * grid.layout().stride(j);
  }
  return index;
}

namespace {

// A copy of the model whose expressions (dynamics, switching) are this thread's own: muparser
// expressions are not thread-safe. Noise objects are shared (their methods are const).
GridModel thread_copy(const GridModel& model) {
  GridModel local = model;
  for (auto& mode : local.modes)
    mode.dynamics = std::shared_ptr<const Dynamics>(mode.dynamics->clone());
  for (auto& sw : local.switches)
    if (auto* e = std::get_if<std::shared_ptr<const Expression>>(&sw.probability))
      *e = std::make_shared<const Expression>((*e)->clone());
  return local;
}

// Computes the rows of a run of states into its own buffers (one per thread).
struct RowWorker {
  GridModel model;
  const std::vector<std::optional<detail::AxisListTable>>& tables;  // per mode
  SpatialDistribution spatial;
  std::vector<Index> cell_index;
  std::vector<std::span<const Entry>> row_lists;
  std::vector<Entry> space;
  std::vector<Real> x, mean, switching;
  std::vector<Eigen::VectorXd> inputs;
  // The chunk's rows: per row its state, action, entry count and dropped mass.
  std::vector<Index> row_state, row_length;
  std::vector<ActionId> row_action;
  std::vector<Real> row_dropped;
  std::vector<StateId> column;
  std::vector<Real> value;
  Index dropped_entries = 0;
  Real max_row_absorbed = 0, max_row_integration_error = 0;
  std::exception_ptr error;

  RowWorker(const GridModel& shared, const std::vector<std::optional<detail::AxisListTable>>& t)
      : model(thread_copy(shared)),
        tables(t),
        spatial(model),
        cell_index(static_cast<std::size_t>(model.grid.dimension())),
        row_lists(cell_index.size()),
        x(static_cast<std::size_t>(model.grid.dimension())),
        mean(x.size()),
        switching(static_cast<std::size_t>(model.num_modes())) {
    for (ActionId a = 0; a < static_cast<ActionId>(model.actions.size()); ++a)
      inputs.push_back(model.actions.input(a));
  }

  void clear() {
    row_state.clear();
    row_length.clear();
    row_action.clear();
    row_dropped.clear();
    column.clear();
    value.clear();
    dropped_entries = 0;
    max_row_absorbed = max_row_integration_error = 0;
    error = nullptr;
  }

  void compute_state(Index s) {
    const Index d = model.grid.dimension(), q = model.num_modes();
    const Index mode = model.mode_of(s);
    const ModeModel& mm = model.modes[static_cast<std::size_t>(mode)];
    const Index source = model.cell_of_state(s);
    model.grid.center(source, x);
    const auto& table = tables[static_cast<std::size_t>(mode)];
    if (table) detail::AxisListTable::cell_indices(model.grid, source, cell_index.data());
    for (ActionId a = 0; a < static_cast<ActionId>(inputs.size()); ++a) {
      const Real* u = inputs[a].data();
      Real dropped = 0;
      if (table) {
        table->lists(a, cell_index.data(), row_lists.data());
        spatial.compute_from_lists(row_lists, model.truncation, space, dropped, dropped_entries);
      } else {
        mm.dynamics->apply(x.data(), u, mean.data());
        for (Index j = 0; j < d; ++j)
          REACH_THROW_UNLESS(std::isfinite(mean[static_cast<std::size_t>(j)]), ModelError,
                             "dynamics of mode '"
                                 << mm.name << "' give a non-finite " << model.grid.axis(j).name()
                                 << "' at " << describe_point(model.grid, x.data())
                                 << " under action '" << model.actions.label(a) << "'");
        spatial.compute(mm.noise, mean.data(), model.truncation, space, dropped, dropped_entries);
      }
      max_row_integration_error = std::max(max_row_integration_error, spatial.row_error);
      Real spatial_mass = dropped;
      for (const auto& e : space)
        spatial_mass += e.second;
      max_row_absorbed = std::max(max_row_absorbed, 1 - spatial_mass);
      model.switching_probabilities(mode, x.data(), u, switching.data());
      const std::size_t before = value.size();
      for (Index to = 0; to < q; ++to) {
        const Real w = switching[static_cast<std::size_t>(to)];
        if (w == 0) continue;
        for (const auto& [cell, p] : space) {
          const Real v = w * p;
          if (v >= model.truncation && v > 0) {
            column.push_back(static_cast<StateId>(model.state_index(to, cell)));
            value.push_back(v);
          } else {
            dropped += v;
            ++dropped_entries;
          }
        }
      }
      row_state.push_back(s);
      row_action.push_back(a);
      row_length.push_back(static_cast<Index>(value.size() - before));
      row_dropped.push_back(dropped);
    }
  }
};

// One computed chunk into the kernel and the report, in chunk order.
void add_chunk(KernelBuilder& builder, KernelBuildReport& report, const RowWorker& w) {
  builder.add_rows(w.row_state, w.row_action, w.row_length, w.column, w.value);
  for (Real dropped : w.row_dropped) {
    report.max_row_dropped = std::max(report.max_row_dropped, dropped);
    report.total_dropped += dropped;
  }
  report.dropped_entries += w.dropped_entries;
  report.max_row_absorbed = std::max(report.max_row_absorbed, w.max_row_absorbed);
  report.max_row_integration_error =
      std::max(report.max_row_integration_error, w.max_row_integration_error);
}

}  // namespace

GridKernel build_grid_kernel(const GridModel& model, const std::function<void(double)>& progress,
                             int requested_threads, const NonzeroEstimate* estimate) {
  // States are cut into fixed chunks (independent of the thread count), computed in parallel
  // and appended in chunk order: the kernel, the report and any error are those of the
  // sequential loop, and at most one chunk per thread is held besides the final arrays.
  model.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Index n = model.num_states();
  const Index m = model.actions.size();
  KernelBuilder builder(n, model.actions);
  const Real nnz_estimate = (estimate ? *estimate : estimate_nonzeros(model)).nonzeros;
  builder.reserve(n * m, static_cast<Index>(std::min(nnz_estimate, 4e9)));

  KernelBuildReport report;
  report.truncation = model.truncation;
  constexpr Index kChunk = 32;
  const Index chunks = (n + kChunk - 1) / kChunk;
  // Unless a count is asked for, small kernels are built on one thread. Their ordered hand-off of
  // chunks gains little when the machine is idle (the camera kernel, 21 060 rows: 3.7 ms on two
  // threads, 4.5 ms on one, bench/surveillance_bench.cpp) and collapses when the other core is
  // busy (64% of the time spinning in libgomp, perf). "Small" counts rows and entries: BAS-4D
  // has only 28 800 rows but 8.9e7 entries, and on one thread it built in 1.8-2.0 s, against
  // 1.0 s on two (bench/kernel_bench.cpp, 2026-12-17).
  constexpr Index kRowsPerThread = Index{1} << 17;
  constexpr double kEntriesPerThread = 1 << 22;
  const Index work_threads = std::max(
      n * m / kRowsPerThread, static_cast<Index>(std::min(nnz_estimate, 4e9) / kEntriesPerThread));
  const int threads = requested_threads > 0
                          ? worker_threads(requested_threads)
                          : static_cast<int>(std::clamp<Index>(work_threads, 1, worker_threads(0)));
  // Per mode, the per-axis lists of all its rows when there are far fewer lists than rows.
  std::vector<std::optional<detail::AxisListTable>> tables;
  for (Index q = 0; q < model.num_modes(); ++q)
    tables.push_back(
        detail::AxisListTable::build(model, q, detail::AxisListTable::list_limit(model)));
  std::vector<std::unique_ptr<RowWorker>> workers;
  for (int t = 0; t < threads; ++t)
    workers.push_back(std::make_unique<RowWorker>(model, tables));
  const Index report_every = std::max<Index>(1, chunks / 100);
  std::exception_ptr first_error;
  bool failed = false;  // read before computing a chunk: stop early after an error

#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for ordered schedule(static, 1) num_threads(threads)
#endif
  for (Index c = 0; c < chunks; ++c) {
    RowWorker& w = *workers[static_cast<std::size_t>(worker_thread_id())];
    w.clear();
    bool skip;
#ifdef REACH_HAVE_OPENMP
#pragma omp atomic read
#endif
    skip = failed;
    if (!skip) {
      try {
        for (Index s = c * kChunk; s < std::min(n, (c + 1) * kChunk); ++s)
          w.compute_state(s);
      } catch (...) {
        w.error = std::current_exception();
      }
    }
#ifdef REACH_HAVE_OPENMP
#pragma omp ordered
#endif
    {
      if (!first_error && w.error) {
        first_error = w.error;
#ifdef REACH_HAVE_OPENMP
#pragma omp atomic write
#endif
        failed = true;
      }
      if (!first_error) {
        try {  // nothing may leave the OpenMP region: the arrays can fail to grow, progress throw
          add_chunk(builder, report, w);
          if (progress && c % report_every == 0)
            progress(static_cast<double>(c) / static_cast<double>(chunks));
        } catch (...) {
          first_error = std::current_exception();
#ifdef REACH_HAVE_OPENMP
#pragma omp atomic write
#endif
          failed = true;
        }
      }
    }
  }
  if (first_error) std::rethrow_exception(first_error);
  GridKernel out;
  out.kernel = std::make_shared<const TransitionKernel>(builder.build());
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.report = report;
  if (progress) progress(1.0);
  return out;
}

namespace {

// The number of entries the builder keeps for one row with separable noise: tuples of per-axis
// probabilities whose product p has p >= t and w p >= t for the switching weight w. The last
// axis is counted by binary search in its sorted list, so a row costs far less than building it.
class SeparableRowCounter {
 public:
  explicit SeparableRowCounter(const GridModel& model) : model_(model) {
    per_axis_.resize(static_cast<std::size_t>(model.grid.dimension()));
    scratch_.resize(per_axis_.size());
  }
  // Prepares the row at `m`; returns the work it and its count take (in list elements, a CDF
  // evaluation weighing as 20).
  double prepare(const Noise& noise, const Real* m) {
    lists_.resize(per_axis_.size());
    for (std::size_t j = 0; j < lists_.size(); ++j)
      // Remembered as the builder remembers them: the camera model's 4096 sampled rows have
      // a few hundred distinct means per axis (1.1 ms without the cache, for 21 060 rows).
      lists_[j] = cache_.get(model_.grid.axis(static_cast<Index>(j)), model_.boundaries[j], noise,
                             static_cast<Index>(j), m[j], scratch_[j]);
    return prepare_lists(lists_);
  }
  // The same for a row whose per-axis lists are known (the builder's tables).
  double prepare_lists(std::span<const std::span<const Entry>> lists) {
    const auto d = per_axis_.size();
    double work = 0, product = 1;
    for (std::size_t j = 0; j < d; ++j) {
      const auto& list = lists[j];
      auto& v = per_axis_[j];
      v.clear();
      for (const auto& e : list)
        v.push_back(e.second);
      std::sort(v.begin(), v.end(), std::greater<>());
      work += 20.0 * static_cast<double>(list.size());
      if (j + 1 < d) product *= static_cast<double>(v.size());
    }
    work += product * std::log2(2.0 + static_cast<double>(per_axis_.back().size()));
    max_suffix_.assign(d + 1, 1.0);
    for (std::size_t j = d; j-- > 0;)
      max_suffix_[j] = (per_axis_[j].empty() ? 0.0 : per_axis_[j].front()) * max_suffix_[j + 1];
    return work;
  }
  double count(Real threshold) const { return recurse(0, 1.0, threshold); }

 private:
  double recurse(std::size_t j, Real partial, Real threshold) const {
    const std::size_t d = per_axis_.size();
    if (partial * max_suffix_[j] < threshold) return 0;
    const auto& v = per_axis_[j];
    if (j + 1 == d) {
      // Entries p_j with partial * p_j >= threshold (v is sorted descending).
      auto it = std::partition_point(v.begin(), v.end(),
                                     [&](Real p) { return partial * p >= threshold; });
      return static_cast<double>(it - v.begin());
    }
    double n = 0;
    for (Real p : v) {
      if (partial * p * max_suffix_[j + 1] < threshold) break;  // the rest are smaller
      n += recurse(j + 1, partial * p, threshold);
    }
    return n;
  }
  const GridModel& model_;
  std::vector<std::vector<Real>> per_axis_;
  std::vector<Real> max_suffix_;
  detail::AxisDistributionCache cache_;
  std::vector<std::span<const Entry>> lists_;
  std::vector<std::vector<Entry>> scratch_;  // per axis
};

}  // namespace

NonzeroEstimate estimate_nonzeros(const GridModel& model) {
  // The kernel's rows are counted exactly as the builder would keep their entries, for a seeded
  // uniform sample of (state, action) pairs (all of them for small models), and the mean is
  // scaled up. Separable noise is counted without computing the entries (SeparableRowCounter);
  // discrete noise by building the row; correlated Gaussian rows would need the costly box
  // integrals, so they count the cells the builder visits (an upper bound).
  model.validate();
  const Index d = model.grid.dimension();
  const Index q = model.num_modes();
  const Index m = model.actions.size();
  const double rows = static_cast<double>(model.num_states()) * static_cast<double>(m);
  constexpr Index kSample = 4096;
  constexpr double kWorkBudget = 5e7;  // list elements visited in all, then sampling stops
  NonzeroEstimate est;
  est.rows = rows;
  std::mt19937_64 rng(20261213);
  std::uniform_int_distribution<Index> pick(0, model.num_states() * m - 1);
  SpatialDistribution spatial(model);
  SeparableRowCounter counter(model);
  std::vector<Entry> space;
  std::vector<Real> x(static_cast<std::size_t>(d)), mean(static_cast<std::size_t>(d));
  std::vector<Real> switching(static_cast<std::size_t>(q));
  const bool all_rows = rows <= kSample;
  double counted = 0, work = 0;
  Index sampled = 0;
  // The builder's per-axis list tables where it would use them (the same lists, so the same
  // counts), instead of a mean and a cache lookup per row and axis; only small ones, since at
  // most kSample rows are counted (a model refused for its size must be refused quickly).
  std::vector<std::optional<detail::AxisListTable>> tables;
  std::vector<bool> wide;  // rows bounded from the noise's shape (detail::wide_row_bound)
  const double list_limit = std::min<double>(kSample, detail::AxisListTable::list_limit(model));
  for (Index mode = 0; mode < q; ++mode) {
    wide.push_back(detail::has_wide_rows(model, model.modes[static_cast<std::size_t>(mode)].noise));
    tables.push_back(wide.back() ? std::nullopt
                                 : detail::AxisListTable::build(model, mode, list_limit));
  }
  std::vector<Index> cell_index(static_cast<std::size_t>(d));
  std::vector<std::span<const Entry>> lists(cell_index.size());
  for (Index i = 0; i < (all_rows ? static_cast<Index>(rows) : kSample); ++i) {
    if (!all_rows && sampled >= 64 && work > kWorkBudget) break;
    const Index row = all_rows ? i : pick(rng);
    const Index s = row / m;
    const auto a = static_cast<ActionId>(row % m);
    const Index mode = model.mode_of(s);
    const ModeModel& mm = model.modes[static_cast<std::size_t>(mode)];
    const Index cell = model.cell_of_state(s);
    model.grid.center(cell, x);
    const Eigen::VectorXd u = model.actions.input(a);
    ++sampled;
    const auto& table = tables[static_cast<std::size_t>(mode)];
    if (table) {
      detail::AxisListTable::cell_indices(model.grid, cell, cell_index.data());
      table->lists(a, cell_index.data(), lists.data());
    } else {
      mm.dynamics->apply(x.data(), u.data(), mean.data());
      bool finite = true;
      for (Real v : mean)
        finite = finite && std::isfinite(v);
      if (!finite) continue;  // the builder reports it
    }
    model.switching_probabilities(mode, x.data(), u.data(), switching.data());
    if (table) {
      work += counter.prepare_lists(lists);
      for (Real w : switching)
        if (w > 0) counted += counter.count(std::max(model.truncation, model.truncation / w));
    } else if (wide[static_cast<std::size_t>(mode)]) {
      const double cells = detail::wide_row_bound(model, mm.noise, mean.data());
      work += 1;
      for (Real w : switching)
        counted += w > 0 ? cells : 0;
      est.upper_bound_only = true;
    } else if (noise_is_separable(mm.noise)) {
      work += counter.prepare(mm.noise, mean.data());
      for (Real w : switching)
        if (w > 0) counted += counter.count(std::max(model.truncation, model.truncation / w));
    } else if (const auto* g = std::get_if<CorrelatedGaussianNoise>(&mm.noise)) {
      const double cells = spatial.correlated_rows(*g).candidate_cells(mean.data());
      work += 1;  // counting a row does not evaluate it
      for (Real w : switching)
        counted += w > 0 ? cells : 0;
      est.upper_bound_only = true;
    } else {
      Real dropped = 0;
      Index dropped_entries = 0;
      spatial.compute(mm.noise, mean.data(), model.truncation, space, dropped, dropped_entries);
      work += static_cast<double>(space.size());
      for (Real w : switching) {
        if (w == 0) continue;
        for (const auto& e : space)
          counted += (w * e.second >= model.truncation && w * e.second > 0);
      }
    }
  }
  est.exact = all_rows;
  est.nonzeros = counted / static_cast<double>(std::max<Index>(sampled, 1)) * rows;
  // A sample's mean is within a few percent of the whole; the margin keeps the estimate above.
  if (!est.exact) est.nonzeros *= 1.1;
  return est;
}

}  // namespace reach
