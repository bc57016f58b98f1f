#include "reach/model/grid_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "correlated_rows.h"
#include "reach/core/error.h"
#include "reach/model/kernel_builder.h"

namespace reach {

namespace {

using Entry = std::pair<Index, Real>;  // (cell or state, probability)

std::string describe_point(const Grid& grid, const Real* x) {
  std::ostringstream s;
  s << "(";
  for (Index j = 0; j < grid.dimension(); ++j)
    s << (j ? ", " : "") << grid.axis(j).name() << " = " << std::setprecision(6) << x[j];
  s << ")";
  return s.str();
}

Index wrap(Index i, Index n) {
  Index r = i % n;
  return r < 0 ? r + n : r;
}

void sort_and_merge(std::vector<Entry>& list) {
  std::sort(list.begin(), list.end(),
            [](const Entry& a, const Entry& b) { return a.first < b.first; });
  std::size_t out = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (out > 0 && list[out - 1].first == list[i].first)
      list[out - 1].second += list[i].second;
    else
      list[out++] = list[i];
  }
  list.resize(out);
}

// P(m + w_axis in cell i) for every cell the noise reaches, with the axis's boundary.
void axis_distribution(const Axis& ax, Boundary b, const Noise& noise, Index axis, Real m,
                       std::vector<Entry>& out) {
  out.clear();
  const Real h = ax.step(), lo = ax.domain_lo();
  const Index n = ax.size();
  const Real R = separable_support(noise, axis);
  // A periodic axis sees the mean modulo its period (so a huge mean stays near the grid).
  if (b == Boundary::Periodic) {
    const Real L = ax.domain_hi() - lo;
    m = lo + std::fmod(std::fmod(m - lo, L) + L, L);
  }
  // Cell indices of points far off the grid are clamped before the conversion to an integer
  // (a double beyond the integer range would be undefined behaviour); such cells hold no mass.
  auto virtual_cell = [&](Real x) {
    const Real c = std::floor((x - lo) / h);
    return static_cast<Index>(
        std::clamp<Real>(c, -1.0 - static_cast<Real>(n), 2.0 * static_cast<Real>(n)));
  };
  Index i0 = virtual_cell(m - R), i1 = virtual_cell(m + R);
  // The upper edge itself belongs to the last cell (see the absorbing case below).
  if (i0 == n && m - R <= lo + static_cast<Real>(n) * h) i0 = n - 1;
  auto cell_prob = [&](Index i, bool open_below, bool open_above) {
    Real a = open_below ? -INFINITY : lo + static_cast<Real>(i) * h;
    Real c = open_above ? INFINITY : lo + static_cast<Real>(i + 1) * h;
    return separable_interval_probability(noise, axis, m, a, c);
  };
  switch (b) {
    case Boundary::Absorb:
      for (Index i = std::max<Index>(i0, 0); i <= std::min<Index>(i1, n - 1); ++i) {
        Real p = cell_prob(i, false, false);
        // The grid's upper edge belongs to the last cell, as in Axis::cell_of (which simulation
        // uses): a point mass exactly on it stays in the grid.
        if (i == n - 1) {
          const Real top = lo + static_cast<Real>(n) * h;
          p += separable_interval_probability(noise, axis, m, top, std::nextafter(top, INFINITY));
        }
        if (p > 0) out.emplace_back(i, p);
      }
      return;
    case Boundary::Saturate:
      i0 = std::clamp<Index>(i0, 0, n - 1);
      i1 = std::clamp<Index>(i1, 0, n - 1);
      for (Index i = i0; i <= i1; ++i) {
        Real p = cell_prob(i, i == 0, i == n - 1);
        if (p > 0) out.emplace_back(i, p);
      }
      return;
    case Boundary::Periodic:
      for (Index i = i0; i <= i1; ++i) {
        Real p = cell_prob(i, false, false);
        if (p > 0) out.emplace_back(wrap(i, n), p);
      }
      sort_and_merge(out);
      return;
  }
}

// Builds one row's spatial distribution over grid cells (sorted, merged, truncated).
class SpatialDistribution {
 public:
  SpatialDistribution(const GridModel& model) : model_(model) {
    per_axis_.resize(static_cast<std::size_t>(model.grid.dimension()));
  }

  // Fills `out` with (cell, p) for mean m under `noise`; adds dropped mass to `dropped`.
  void compute(const Noise& noise, const Real* m, Real threshold, std::vector<Entry>& out,
               Real& dropped, Index& dropped_entries) {
    out.clear();
    row_error = 0;
    if (noise_is_separable(noise))
      separable(noise, m, threshold, out, dropped, dropped_entries);
    else if (const auto* g = std::get_if<CorrelatedGaussianNoise>(&noise))
      correlated(*g, m, threshold, out, dropped, dropped_entries);
    else
      discrete(std::get<DiscreteNoise>(noise), m, threshold, out, dropped, dropped_entries);
  }

 private:
  void separable(const Noise& noise, const Real* m, Real threshold, std::vector<Entry>& out,
                 Real& dropped, Index& dropped_entries) {
    const Grid& grid = model_.grid;
    const auto d = static_cast<std::size_t>(grid.dimension());
    max_suffix_.assign(d + 1, 1.0);
    sum_suffix_.assign(d + 1, 1.0);
    for (std::size_t j = 0; j < d; ++j)
      axis_distribution(grid.axis(static_cast<Index>(j)), model_.boundaries[j], noise,
                        static_cast<Index>(j), m[j], per_axis_[j]);
    for (std::size_t j = d; j-- > 0;) {
      Real mx = 0, sm = 0;
      for (const auto& e : per_axis_[j]) {
        mx = std::max(mx, e.second);
        sm += e.second;
      }
      max_suffix_[j] = mx * max_suffix_[j + 1];
      sum_suffix_[j] = sm * sum_suffix_[j + 1];
    }
    recurse(0, 1.0, 0, threshold, out, dropped, dropped_entries);
  }

  // Tensor product of the per-axis lists in C order (so cells come out sorted), pruning
  // subtrees whose largest possible entry is below the threshold.
  void recurse(std::size_t j, Real partial, Index index, Real threshold, std::vector<Entry>& out,
               Real& dropped, Index& dropped_entries) {
    const std::size_t d = per_axis_.size();
    if (j == d) {
      if (partial >= threshold) {
        out.emplace_back(index, partial);
      } else {
        dropped += partial;
        ++dropped_entries;
      }
      return;
    }
    if (partial * max_suffix_[j] < threshold) {
      dropped += partial * sum_suffix_[j];
      ++dropped_entries;
      return;
    }
    const Index stride = model_.grid.layout().stride(static_cast<Index>(j));
    for (const auto& [i, p] : per_axis_[j])
      recurse(j + 1, partial * p, index + i * stride, threshold, out, dropped, dropped_entries);
  }

  void correlated(const CorrelatedGaussianNoise& g, const Real* m, Real threshold,
                  std::vector<Entry>& out, Real& dropped, Index& dropped_entries) {
    correlated_rows(g).compute(m, threshold, out, dropped, dropped_entries, row_error);
  }

 public:
  detail::CorrelatedRows& correlated_rows(const CorrelatedGaussianNoise& g) {
    auto& rows = correlated_[&g];
    if (!rows) rows = std::make_unique<detail::CorrelatedRows>(model_.grid, model_.boundaries, g);
    return *rows;
  }
  /// Numerical integration error bound of the last row computed (correlated noise only).
  Real row_error = 0;

 private:
  void discrete(const DiscreteNoise& noise, const Real* m, Real threshold, std::vector<Entry>& out,
                Real& dropped, Index& dropped_entries) {
    const Index d = model_.grid.dimension();
    std::vector<Real> y(static_cast<std::size_t>(d));
    for (Eigen::Index k = 0; k < noise.points.rows(); ++k) {
      for (Index j = 0; j < d; ++j)
        y[static_cast<std::size_t>(j)] = m[j] + noise.points(k, j);
      if (!model_.apply_boundaries(y.data())) continue;  // absorbed
      Index cell = model_.locate(y.data());
      if (cell >= 0) out.emplace_back(cell, noise.probabilities(k));
    }
    sort_and_merge(out);
    std::size_t kept = 0;
    for (const auto& e : out) {
      if (e.second >= threshold) {
        out[kept++] = e;
      } else {
        dropped += e.second;
        ++dropped_entries;
      }
    }
    out.resize(kept);
  }

  const GridModel& model_;
  std::vector<std::vector<Entry>> per_axis_;
  std::vector<Real> max_suffix_, sum_suffix_;
  std::map<const CorrelatedGaussianNoise*, std::unique_ptr<detail::CorrelatedRows>> correlated_;
};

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

GridKernel build_grid_kernel(const GridModel& model, const std::function<void(double)>& progress) {
  model.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Index cells = model.grid.size();
  const Index d = model.grid.dimension();
  const Index q = model.num_modes();
  const Index m = model.actions.size();
  KernelBuilder builder(model.num_states(), model.actions);
  const Real nnz_estimate = estimate_nonzeros(model).nonzeros;
  builder.reserve(model.num_states() * m, static_cast<Index>(std::min(nnz_estimate, 4e9)));

  KernelBuildReport report;
  report.truncation = model.truncation;
  SpatialDistribution spatial(model);
  std::vector<Entry> space;
  std::vector<Real> x(static_cast<std::size_t>(d)), mean(static_cast<std::size_t>(d));
  std::vector<Real> switching(static_cast<std::size_t>(q));
  std::vector<Eigen::VectorXd> inputs;
  for (ActionId a = 0; a < static_cast<ActionId>(m); ++a)
    inputs.push_back(model.actions.input(a));
  const Index report_every = std::max<Index>(1, model.num_states() / 100);

  for (Index mode = 0; mode < q; ++mode) {
    const ModeModel& mm = model.modes[static_cast<std::size_t>(mode)];
    for (Index c = 0; c < cells; ++c) {
      const Index s = model.state_index(mode, c);
      if (progress && s % report_every == 0)
        progress(static_cast<double>(s) / static_cast<double>(model.num_states()));
      model.grid.center(c, x);
      for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
        const Real* u = inputs[a].data();
        mm.dynamics->apply(x.data(), u, mean.data());
        for (Index j = 0; j < d; ++j)
          REACH_THROW_UNLESS(std::isfinite(mean[static_cast<std::size_t>(j)]), ModelError,
                             "dynamics of mode '"
                                 << mm.name << "' give a non-finite " << model.grid.axis(j).name()
                                 << "' at " << describe_point(model.grid, x.data())
                                 << " under action '" << model.actions.label(a) << "'");
        Real row_dropped = 0;
        spatial.compute(mm.noise, mean.data(), model.truncation, space, row_dropped,
                        report.dropped_entries);
        report.max_row_integration_error =
            std::max(report.max_row_integration_error, spatial.row_error);
        Real spatial_mass = row_dropped;
        for (const auto& e : space)
          spatial_mass += e.second;
        report.max_row_absorbed = std::max(report.max_row_absorbed, 1 - spatial_mass);
        model.switching_probabilities(mode, x.data(), u, switching.data());
        builder.add_row(s, a);
        for (Index to = 0; to < q; ++to) {
          const Real w = switching[static_cast<std::size_t>(to)];
          if (w == 0) continue;
          for (const auto& [cell, p] : space) {
            const Real v = w * p;
            if (v >= model.truncation && v > 0) {
              builder.add_entry(model.state_index(to, cell), v);
            } else {
              row_dropped += v;
              ++report.dropped_entries;
            }
          }
        }
        report.max_row_dropped = std::max(report.max_row_dropped, row_dropped);
        report.total_dropped += row_dropped;
      }
    }
  }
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
  }
  // Prepares the row at `m`; returns the work it and its count take (in list elements, a CDF
  // evaluation weighing as 20).
  double prepare(const Noise& noise, const Real* m) {
    const auto d = per_axis_.size();
    double work = 0, product = 1;
    std::vector<Entry> list;
    for (std::size_t j = 0; j < d; ++j) {
      axis_distribution(model_.grid.axis(static_cast<Index>(j)), model_.boundaries[j], noise,
                        static_cast<Index>(j), m[j], list);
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
  for (Index i = 0; i < (all_rows ? static_cast<Index>(rows) : kSample); ++i) {
    if (!all_rows && sampled >= 64 && work > kWorkBudget) break;
    const Index row = all_rows ? i : pick(rng);
    const Index s = row / m;
    const auto a = static_cast<ActionId>(row % m);
    const Index mode = model.mode_of(s);
    const ModeModel& mm = model.modes[static_cast<std::size_t>(mode)];
    model.grid.center(model.cell_of_state(s), x);
    const Eigen::VectorXd u = model.actions.input(a);
    mm.dynamics->apply(x.data(), u.data(), mean.data());
    ++sampled;
    bool finite = true;
    for (Real v : mean)
      finite = finite && std::isfinite(v);
    if (!finite) continue;  // the builder reports it
    model.switching_probabilities(mode, x.data(), u.data(), switching.data());
    if (noise_is_separable(mm.noise)) {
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
