// SPDX-License-Identifier: Apache-2.0
#include "reach/bounds/plain_intervals.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "interval_tables.h"
#include "reach/core/error.h"
#include "reach/core/memory.h"

namespace reach {

namespace {

constexpr Real kUnit = 0x1p-53;

// One row of every state's rows: the factors of each axis and the switching bounds.
void append_row(const IntervalAbstraction& A, Index x, ActionId a, PlainIntervals& out,
                std::vector<IntervalFactor>& f, std::vector<Real>& wl, std::vector<Real>& wh) {
  const GridModel& model = A.model();
  const Index d = model.grid.dimension(), cells = model.grid.size();
  for (Index i = 0; i < d; ++i)
    f[static_cast<std::size_t>(i)] = A.factor(x, a, i);
  A.switch_bounds(x, a, wl.data(), wh.data());
  // A product of d + 1 numbers errs by at most (d + 1) u relatively; twice that and more.
  const Real rel = 4 * static_cast<Real>(d + 2) * kUnit;
  Real upper = 0;
  for (Index to = 0; to < model.num_modes(); ++to) {
    if (wh[static_cast<std::size_t>(to)] <= 0) continue;
    bool empty = false;
    for (const auto& fi : f)
      empty = empty || fi.size() == 0;
    if (empty) continue;
    std::vector<Index> k(static_cast<std::size_t>(d), 0);
    while (true) {
      Real l = wl[static_cast<std::size_t>(to)], h = wh[static_cast<std::size_t>(to)];
      Index flat = 0;
      for (Index i = 0; i < d; ++i) {
        const auto& fi = f[static_cast<std::size_t>(i)];
        const auto ki = static_cast<std::size_t>(k[static_cast<std::size_t>(i)]);
        l *= fi.lo[ki];
        h *= fi.hi[ki];
        flat = flat * model.grid.axis(i).size() + fi.first + k[static_cast<std::size_t>(i)];
      }
      if (h > 0) {
        out.column.push_back(static_cast<StateId>(to * cells + flat));
        out.lo.push_back(l * (1 - rel));
        out.hi.push_back(std::min<Real>(1, h * (1 + rel)));
        upper += out.hi.back();
      }
      Index i = d;
      while (i-- > 0 && ++k[static_cast<std::size_t>(i)] == f[static_cast<std::size_t>(i)].size())
        k[static_cast<std::size_t>(i)] = 0;
      if (i < 0) break;
    }
  }
  Real stay_lo = 1, stay_hi = 1, rest = 0;
  for (const auto& fi : f) {
    stay_lo *= 1 - fi.out_hi;
    stay_hi *= 1 - fi.out_lo;
    rest += fi.rest;
  }
  const Real abs = 4 * static_cast<Real>(d + 2) * kUnit;
  out.sink_lo.push_back(std::max<Real>(0, 1 - stay_hi - abs));
  out.sink_hi.push_back(std::min<Real>(1, 1 - stay_lo + abs));
  out.rest.push_back(std::min<Real>(1, rest * (1 + rel) + abs));
  upper += out.sink_hi.back() + out.rest.back();
  const Index len = static_cast<Index>(out.column.size() - out.start.back());
  out.margin.push_back(detail::o_margin(len, upper));
  out.start.push_back(out.column.size());
}

class PlainView final : public KernelOperator {
 public:
  PlainView(std::shared_ptr<const PlainIntervals> p, BoundSide side)
      : p_(std::move(p)), side_(side) {}
  std::string storage() const override {
    return side_ == BoundSide::Lower ? "plain_interval_lower" : "plain_interval_upper";
  }
  Index num_states() const override { return p_->num_states(); }
  Index num_actions() const override { return p_->num_actions(); }
  RowGroups row_groups() const override { return RowGroups::uniform(num_states(), num_actions()); }
  const KernelDeficit& deficit() const override { return none_; }
  double stored_bytes() const override { return p_->bytes(); }
  std::string summary() const override {
    char line[160];
    std::snprintf(line, sizeof line, "plain interval MDP (%s bound): %zu interval entries",
                  side_ == BoundSide::Lower ? "lower" : "upper", p_->column.size());
    return line;
  }
  void optimise(StateBlock block, Direction direction, const Real* v, Real* best, ActionId* arg,
                OperatorWorkspace*, int) const override {
    std::vector<std::int32_t> scratch;
    const Index m = num_actions();
    for (Index s = block.begin; s < block.end; ++s) {
      const auto i = static_cast<std::size_t>(s - block.begin);
      for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
        const Real h = p_->expectation(side_, s * m + a, v, scratch);
        if (a == 0 || (direction == Direction::Sup ? h > best[i] : h < best[i])) {
          best[i] = h;
          arg[i] = a;
        }
      }
    }
  }
  void evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                OperatorWorkspace*, int) const override {
    std::vector<std::int32_t> scratch;
    for (Index s = block.begin; s < block.end; ++s) {
      const ActionId a = actions[s - block.begin];
      REACH_THROW_UNLESS(a < num_actions(), ModelError,
                         "action " << a << " is not enabled in state " << s);
      out[s - block.begin] = p_->expectation(side_, s * num_actions() + a, v, scratch);
    }
  }
  void stage(const StageCoefficients& c, Direction direction, const Real* next, Real* out,
             ActionId* policy, OperatorWorkspace* work, int threads, std::span<Real> best,
             std::span<ActionId> arg, ClampStats&) const override {
    const Index n = num_states();
    optimise({0, n}, direction, next, best.data(), arg.data(), work, threads);
    detail::combine_bound_stage(side_, c, best.data(), arg.data(), out, policy, n);
  }
  RowView row(Index, RowBuffer&) const override {
    throw UnsupportedError("an interval MDP's rows are intervals, not probabilities");
  }
  double materialized_bytes() const override { return 0; }
  std::shared_ptr<const TransitionKernel> materialize(double) const override {
    throw UnsupportedError("an interval MDP is not a matrix: it cannot be materialized");
  }

 private:
  std::shared_ptr<const PlainIntervals> p_;
  BoundSide side_;
  KernelDeficit none_;
};

}  // namespace

double PlainIntervals::estimate_bytes(const IntervalAbstraction& A) {
  const GridModel& model = A.model();
  double per_row = 1;
  for (Index i = 0; i < model.grid.dimension(); ++i)
    per_row *= static_cast<double>(A.factor(0, 0, i).size() + 2);
  return static_cast<double>(model.num_states() * model.actions.size()) *
         (per_row * model.num_modes() * 20 + 40);
}

std::shared_ptr<const PlainIntervals> PlainIntervals::build(const IntervalAbstraction& A,
                                                            double memory_limit) {
  const double bytes = estimate_bytes(A);
  const double limit = memory_limit > 0 ? memory_limit : 0.9 * available_memory_bytes();
  REACH_THROW_UNLESS(bytes <= limit, ModelError,
                     "the plain interval MDP would need about "
                         << bytes / (1 << 30) << " GiB, more than the " << limit / (1 << 30)
                         << " GiB available; use the "
                            "product form");
  auto p = std::shared_ptr<PlainIntervals>(new PlainIntervals());
  const GridModel& model = A.model();
  p->num_states_ = model.num_states();
  p->num_actions_ = model.actions.size();
  p->start.push_back(0);
  std::vector<IntervalFactor> f(static_cast<std::size_t>(model.grid.dimension()));
  std::vector<Real> wl(static_cast<std::size_t>(model.num_modes())), wh(wl);
  for (Index x = 0; x < p->num_states_; ++x)
    for (ActionId a = 0; a < static_cast<ActionId>(p->num_actions_); ++a)
      append_row(A, x, a, *p, f, wl, wh);
  return p;
}

double PlainIntervals::bytes() const {
  return static_cast<double>(column.size()) * 20 + static_cast<double>(start.size()) * 40;
}

Real PlainIntervals::expectation(BoundSide side, Index r, const Real* v,
                                 std::vector<std::int32_t>& order) const {
  const auto ru = static_cast<std::size_t>(r);
  const std::size_t b = start[ru], e = start[ru + 1];
  Real sum = 0, mass = sink_lo[ru];
  for (std::size_t k = b; k < e; ++k) {
    sum += lo[k] * v[column[k]];
    mass += lo[k];
  }
  Real left = 1 - mass;
  if (side == BoundSide::Lower)
    left -= (sink_hi[ru] - sink_lo[ru]) + rest[ru];  // valued 0
  else {
    const Real to_rest = std::min(rest[ru], left);  // valued 1
    sum += to_rest;
    left -= to_rest;
  }
  if (left > 0) {
    order.resize(e - b);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::int32_t i, std::int32_t j) {
      const Real vi = v[column[b + static_cast<std::size_t>(i)]];
      const Real vj = v[column[b + static_cast<std::size_t>(j)]];
      return vi < vj || (vi == vj && i < j);
    });
    const std::size_t n = order.size();
    for (std::size_t t = 0; t < n && left > 0; ++t) {
      const std::size_t k =
          b + static_cast<std::size_t>(side == BoundSide::Lower ? order[t] : order[n - 1 - t]);
      const Real take = std::min(hi[k] - lo[k], left);
      sum += take * v[column[k]];
      left -= take;
    }
  }
  return side == BoundSide::Lower ? std::max<Real>(0, sum - margin[ru])
                                  : std::min<Real>(1, sum + margin[ru]);
}

std::shared_ptr<const KernelOperator> PlainIntervals::view(BoundSide side) const {
  return std::make_shared<const PlainView>(shared_from_this(), side);
}

}  // namespace reach
