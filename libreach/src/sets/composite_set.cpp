// SPDX-License-Identifier: Apache-2.0
// Union, intersection, complement and time-indexed sets. Named sets make them a DAG: one set may
// be a child of many (s_i = union(ref s_{i+1}, ref s_{i+1})), and a walk of the tree below visits
// it once per path, 2^30 times at 30 levels (issue 30). So each composite summarises its children
// when it is built (random, step-dependent, standard error, depth, number of paths), and a query
// of a composite with many paths goes through a memo that evaluates each distinct set once.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "reach/core/error.h"
#include "reach/sets/state_set.h"

namespace reach {

namespace {

using Range = std::optional<std::pair<Real, Real>>;

// Ranges of composite sets are computed in floating point from the children's: widened by this.
constexpr Real kCombinationSlack = 1e-15;
// Up to this many paths to the leaves, a plain walk of the tree is cheaper than a memo.
constexpr std::uint64_t kMemoPaths = 64;
constexpr std::uint64_t kManyPaths = std::numeric_limits<std::uint64_t>::max() / 2;

Range indicator_range(bool all, bool some) {
  return std::pair<Real, Real>{all ? 1 : 0, some ? 1 : 0};
}
Range widened(Real a, Real b) {
  return std::pair<Real, Real>{std::clamp<Real>(a - kCombinationSlack, 0, 1),
                               std::clamp<Real>(b + kCombinationSlack, 0, 1)};
}

// A reference to a callable R(const StateSet&): a child's value, from the tree walk or the memo.
template <class R>
class ChildValue {
 public:
  template <class F>
  ChildValue(const F& f)  // NOLINT(google-explicit-constructor): passed as a lambda
      : object_(&f), call_([](const void* o, const StateSet& c) -> R {
          return (*static_cast<const F*>(o))(c);
        }) {}
  R operator()(const StateSet& c) const { return call_(object_, c); }

 private:
  const void* object_;
  R (*call_)(const void*, const StateSet&);
};

class Composite : public StateSet {
 public:
  explicit Composite(std::vector<StateSetPtr> children, bool time_indexed = false);

  Real covering(const Real* x, Index q, Index k) const override;
  bool contains(const Real* x, Index q, Index k, const SetDraw& d) const override;
  Range covering_range(const Real* lo, const Real* hi, Index q, Index k) const override;
  void sample(Index k, std::mt19937_64& rng, SetDraw& draw) const override;
  void collect_random_leaves(std::vector<Index>& ids) const override;
  bool is_random() const override { return random_; }
  bool depends_on_step() const override { return by_step_; }
  Real covering_standard_error() const override { return standard_error_; }
  Index depth() const { return depth_; }

  // The operation, on the values of the children it needs at step k.
  virtual Real combine_covering(Index k, ChildValue<Real> child) const = 0;
  virtual bool combine_contains(Index k, ChildValue<bool> child) const = 0;
  virtual Range combine_range(Index k, ChildValue<Range> child) const = 0;
  // The children a draw at step k samples (all, or one step's set).
  virtual void visit_sampled(Index, ChildValue<bool> visit) const {
    for (const auto& c : children_)
      visit(*c);
  }

 protected:
  std::vector<StateSetPtr> children_;

 private:
  friend class LeafCollector;
  bool random_ = false, by_step_ = false;
  Real standard_error_ = 0;
  Index depth_ = 1;
  // Paths from here to the leaves (saturating): all of them, and those one query at one step
  // follows (a time-indexed set follows one step's set: a terminal set of N + 1 children stays
  // on the plain walk).
  std::uint64_t paths_ = 0, query_paths_ = 0;
  Index first_leaf_ = -1;  // a random leaf below, if any
};

const Composite* as_composite(const StateSet& s) {
  return dynamic_cast<const Composite*>(&s);
}

Composite::Composite(std::vector<StateSetPtr> children, bool time_indexed)
    : children_(std::move(children)), by_step_(time_indexed) {
  for (const auto& c : children_) {
    REACH_THROW_UNLESS(c != nullptr, ModelError, "a combination of sets has a null child");
    const Composite* cc = as_composite(*c);
    random_ = random_ || c->is_random();
    by_step_ = by_step_ || c->depends_on_step();
    standard_error_ = std::max(standard_error_, c->covering_standard_error());
    depth_ = std::max(depth_, (cc ? cc->depth_ : 1) + 1);
    paths_ = std::min(kManyPaths, paths_ + (cc ? cc->paths_ : 1));
    const std::uint64_t q = cc ? cc->query_paths_ : 1;
    query_paths_ =
        time_indexed ? std::max(query_paths_, q) : std::min(kManyPaths, query_paths_ + q);
    if (first_leaf_ < 0 && c->is_random()) {
      if (cc) {
        first_leaf_ = cc->first_leaf_;
      } else {
        std::vector<Index> ids;
        c->collect_random_leaves(ids);
        if (!ids.empty()) first_leaf_ = ids.front();
      }
    }
  }
}

// Memoised queries: each distinct set below (leaves too) is evaluated once per query.
template <class T, class Leaf, class Combine>
T memoised(const StateSet& s, std::unordered_map<const StateSet*, T>& memo, const Leaf& leaf,
           const Combine& combine) {
  if (auto it = memo.find(&s); it != memo.end()) return it->second;
  const Composite* c = as_composite(s);
  const T v = c == nullptr ? leaf(s) : combine(*c, [&](const StateSet& child) {
    return memoised<T>(child, memo, leaf, combine);
  });
  memo.emplace(&s, v);
  return v;
}

Real Composite::covering(const Real* x, Index q, Index k) const {
  if (query_paths_ <= kMemoPaths)
    return combine_covering(k, [&](const StateSet& c) { return c.covering(x, q, k); });
  std::unordered_map<const StateSet*, Real> memo;
  return memoised<Real>(
      *this, memo, [&](const StateSet& c) { return c.covering(x, q, k); },
      [&](const Composite& c, const auto& child) { return c.combine_covering(k, child); });
}

bool Composite::contains(const Real* x, Index q, Index k, const SetDraw& d) const {
  if (query_paths_ <= kMemoPaths)
    return combine_contains(k, [&](const StateSet& c) { return c.contains(x, q, k, d); });
  std::unordered_map<const StateSet*, bool> memo;
  return memoised<bool>(
      *this, memo, [&](const StateSet& c) { return c.contains(x, q, k, d); },
      [&](const Composite& c, const auto& child) { return c.combine_contains(k, child); });
}

Range Composite::covering_range(const Real* lo, const Real* hi, Index q, Index k) const {
  if (query_paths_ <= kMemoPaths)
    return combine_range(k, [&](const StateSet& c) { return c.covering_range(lo, hi, q, k); });
  std::unordered_map<const StateSet*, Range> memo;
  return memoised<Range>(
      *this, memo, [&](const StateSet& c) { return c.covering_range(lo, hi, q, k); },
      [&](const Composite& c, const auto& child) { return c.combine_range(k, child); });
}

void Composite::sample(Index k, std::mt19937_64& rng, SetDraw& draw) const {
  if (query_paths_ <= kMemoPaths) {
    visit_sampled(k, [&](const StateSet& c) { return c.sample(k, rng, draw), true; });
    return;
  }
  // Each random set once: a set reached twice is the same draw.
  std::unordered_map<const StateSet*, bool> memo;
  memoised<bool>(
      *this, memo,
      [&](const StateSet& c) { return c.is_random() && (c.sample(k, rng, draw), true); },
      [&](const Composite& c, const auto& child) {
        if (c.is_random()) c.visit_sampled(k, child);
        return true;
      });
}

// The random leaves by a walk that enters each composite once: one entered again reports one
// of its leaves again, which is all the "random set used twice" refusal needs (listing every
// path would list 2^40 ids at 40 levels).
class LeafCollector {
 public:
  explicit LeafCollector(std::vector<Index>& ids) : ids_(ids) {}
  void collect(const StateSet& s) {
    const Composite* c = as_composite(s);
    if (c == nullptr) return s.collect_random_leaves(ids_);
    if (!c->random_) return;
    if (!entered_.insert(c).second) {
      if (c->first_leaf_ >= 0) ids_.push_back(c->first_leaf_);
      return;
    }
    for (const auto& child : c->children_)
      collect(*child);
  }

 private:
  std::vector<Index>& ids_;
  std::unordered_set<const Composite*> entered_;
};

void Composite::collect_random_leaves(std::vector<Index>& ids) const {
  if (!random_) return;
  if (paths_ <= kMemoPaths) {
    for (const auto& c : children_)
      c->collect_random_leaves(ids);
    return;
  }
  LeafCollector(ids).collect(*this);
}

class Union final : public Composite {
 public:
  using Composite::Composite;
  Real combine_covering(Index, ChildValue<Real> child) const override {
    Real miss = 1;
    for (const auto& c : children_)
      miss *= 1 - child(*c);
    return 1 - miss;
  }
  bool combine_contains(Index, ChildValue<bool> child) const override {
    for (const auto& c : children_)
      if (child(*c)) return true;
    return false;
  }
  // 1 - prod(1 - p_i) increases with every p_i.
  Range combine_range(Index, ChildValue<Range> child) const override {
    Real miss_lo = 1, miss_hi = 1;
    for (const auto& c : children_) {
      const Range r = child(*c);
      if (!r) return std::nullopt;
      miss_lo *= 1 - r->second;
      miss_hi *= 1 - r->first;
    }
    return miss_lo == 0 || miss_hi == 1 ? indicator_range(miss_hi == 0, miss_lo < 1)
                                        : widened(1 - miss_hi, 1 - miss_lo);
  }
};

class Intersection final : public Composite {
 public:
  using Composite::Composite;
  Real combine_covering(Index, ChildValue<Real> child) const override {
    Real p = 1;
    for (const auto& c : children_) {
      p *= child(*c);
      if (p == 0) break;
    }
    return p;
  }
  bool combine_contains(Index, ChildValue<bool> child) const override {
    for (const auto& c : children_)
      if (!child(*c)) return false;
    return true;
  }
  // prod p_i increases with every p_i.
  Range combine_range(Index, ChildValue<Range> child) const override {
    Real a = 1, b = 1;
    bool binary = true;
    for (const auto& c : children_) {
      const Range r = child(*c);
      if (!r) return std::nullopt;
      const auto [ra, rb] = *r;
      a *= ra;
      b *= rb;
      binary = binary && (ra == 0 || ra == 1) && (rb == 0 || rb == 1);
    }
    return binary ? Range(std::pair<Real, Real>{a, b}) : widened(a, b);
  }
};

class Complement final : public Composite {
 public:
  explicit Complement(StateSetPtr child) : Composite({std::move(child)}) {}
  Real combine_covering(Index, ChildValue<Real> child) const override {
    return 1 - child(*children_[0]);
  }
  bool combine_contains(Index, ChildValue<bool> child) const override {
    return !child(*children_[0]);
  }
  Range combine_range(Index, ChildValue<Range> child) const override {
    const Range r = child(*children_[0]);
    if (!r) return std::nullopt;
    const bool binary = (r->first == 0 || r->first == 1) && (r->second == 0 || r->second == 1);
    return binary ? Range(std::pair<Real, Real>{1 - r->second, 1 - r->first})
                  : widened(1 - r->second, 1 - r->first);
  }
};

class TimeIndexed final : public Composite {
 public:
  explicit TimeIndexed(std::vector<StateSetPtr> per_step) : Composite(std::move(per_step), true) {}
  const StateSet& at(Index k) const {
    return *children_[static_cast<std::size_t>(
        std::min<Index>(k, static_cast<Index>(children_.size()) - 1))];
  }
  Real combine_covering(Index k, ChildValue<Real> child) const override { return child(at(k)); }
  bool combine_contains(Index k, ChildValue<bool> child) const override { return child(at(k)); }
  Range combine_range(Index k, ChildValue<Range> child) const override { return child(at(k)); }
  void visit_sampled(Index k, ChildValue<bool> visit) const override { visit(at(k)); }
};

}  // namespace

Index nesting_depth(const StateSet& set) {
  const Composite* c = as_composite(set);
  return c ? c->depth() : 1;
}

StateSetPtr make_union(std::vector<StateSetPtr> c) {
  return std::make_shared<Union>(std::move(c));
}
StateSetPtr make_intersection(std::vector<StateSetPtr> c) {
  return std::make_shared<Intersection>(std::move(c));
}
StateSetPtr make_complement(StateSetPtr c) {
  return std::make_shared<Complement>(std::move(c));
}
StateSetPtr make_time_indexed(std::vector<StateSetPtr> per_step) {
  REACH_THROW_UNLESS(!per_step.empty(), ModelError, "time-indexed set: no steps");
  return std::make_shared<TimeIndexed>(std::move(per_step));
}

}  // namespace reach
