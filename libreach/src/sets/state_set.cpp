// SPDX-License-Identifier: Apache-2.0
#include "reach/sets/state_set.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "reach/core/error.h"
#include "reach/core/format.h"
#include "reach/core/random.h"
// Internal to libreach, shared with expr/: outward-rounded interval arithmetic.
#include "../expr/interval.h"
#include "ball_probability.h"

namespace reach {

void size_draw(const StateSet& set, SetDraw& draw) {
  std::vector<Index> ids;
  set.collect_random_leaves(ids);
  for (Index id : ids)
    if (id >= 0 && draw.size() <= static_cast<std::size_t>(id))
      draw.resize(static_cast<std::size_t>(id) + 1);
}

namespace {

using Range = std::optional<std::pair<Real, Real>>;

// 0/1 ranges: certainly inside, possibly inside.
Range indicator_range(bool all, bool some) {
  return std::pair<Real, Real>{all ? 1 : 0, some ? 1 : 0};
}

// Squared distances from a point to the nearest and the farthest point of a box (over some axes),
// as intervals that hold the exact values.
std::pair<Interval, Interval> distance2_range(const std::vector<Index>& axes,
                                              const std::vector<Real>& center, const Real* lo,
                                              const Real* hi) {
  Interval near(0.0, 0.0), far(0.0, 0.0);
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const Interval a = Interval(lo[axes[i]]) - point_interval(center[i]);
    const Interval b = Interval(hi[axes[i]]) - point_interval(center[i]);
    // Nearest: 0 if the box spans the center on this axis, else the nearer end.
    const Interval a2 = boost::numeric::square(a), b2 = boost::numeric::square(b);
    if (a.lower() > 0) {
      near += a2;
    } else if (b.upper() < 0) {
      near += b2;
    } else if (a.upper() > 0 || b.lower() < 0) {  // undecided by rounding: anything between
      near += boost::numeric::hull(Interval(0.0, 0.0), boost::numeric::hull(a2, b2));
    }  // else the box spans the center on this axis: 0
    far += boost::numeric::max(a2, b2);
  }
  return {near, far};
}

class Box final : public StateSet {
 public:
  Box(std::vector<Index> axes, std::vector<Real> lo, std::vector<Real> hi)
      : axes_(std::move(axes)), lo_(std::move(lo)), hi_(std::move(hi)) {}
  bool inside(const Real* x) const {
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      const Real v = x[axes_[i]];
      if (!(v >= lo_[i] && v <= hi_[i])) return false;
    }
    return true;
  }
  Real covering(const Real* x, Index, Index) const override { return inside(x) ? 1.0 : 0.0; }
  bool contains(const Real* x, Index, Index, const SetDraw&) const override { return inside(x); }
  Range covering_range(const Real* lo, const Real* hi, Index, Index) const override {
    // The open box lies in the closed one iff its closure does; it meets it iff the open
    // intervals overlap the closed ones (a point coordinate: lies in them).
    bool all = true, some = true;
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      const Real a = lo[axes_[i]], b = hi[axes_[i]];
      all = all && a >= lo_[i] && b <= hi_[i];
      some = some && (a == b ? a >= lo_[i] && a <= hi_[i] : b > lo_[i] && a < hi_[i]);
    }
    return indicator_range(all, some);
  }

 private:
  std::vector<Index> axes_;
  std::vector<Real> lo_, hi_;
};

class Ball final : public StateSet {
 public:
  Ball(std::vector<Index> axes, std::vector<Real> center, Real radius)
      : axes_(std::move(axes)), center_(std::move(center)), radius_(radius), r2_(radius * radius) {}
  bool inside(const Real* x) const {
    Real s = 0;
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      const Real d = x[axes_[i]] - center_[i];
      s += d * d;
    }
    return s <= r2_;
  }
  Real covering(const Real* x, Index, Index) const override { return inside(x) ? 1.0 : 0.0; }
  bool contains(const Real* x, Index, Index, const SetDraw&) const override { return inside(x); }
  Range covering_range(const Real* lo, const Real* hi, Index, Index) const override {
    // Decided with enclosures of the exact distances (over the closed box) and of r^2: the open
    // box meets the ball only if its closure comes strictly closer than r (or is a point).
    const auto [near, far] = distance2_range(axes_, center_, lo, hi);
    const Interval r2 = boost::numeric::square(Interval(radius_));
    bool point = true;
    for (Index a : axes_)
      point = point && lo[a] == hi[a];
    return indicator_range(far.upper() <= r2.lower(),
                           point ? near.lower() <= r2.upper() : near.lower() < r2.upper());
  }

 private:
  std::vector<Index> axes_;
  std::vector<Real> center_;
  Real radius_, r2_;
};

class Polytope final : public StateSet {
 public:
  Polytope(std::vector<Index> axes, Eigen::MatrixXd A, Eigen::VectorXd b)
      : axes_(std::move(axes)), A_(std::move(A)), b_(std::move(b)) {}
  bool inside(const Real* x) const {
    for (Eigen::Index r = 0; r < A_.rows(); ++r) {
      Real s = 0;
      for (std::size_t i = 0; i < axes_.size(); ++i)
        s += A_(r, static_cast<Eigen::Index>(i)) * x[axes_[i]];
      if (s > b_(r)) return false;
    }
    return true;
  }
  Real covering(const Real* x, Index, Index) const override { return inside(x) ? 1.0 : 0.0; }
  bool contains(const Real* x, Index, Index, const SetDraw&) const override { return inside(x); }
  Range covering_range(const Real* lo, const Real* hi, Index, Index) const override {
    // Inside if every constraint holds over the whole box; possibly inside unless one fails
    // over all of it (a box meeting each half-space may still miss their intersection: the
    // upper end is then 1, loose but sound).
    bool all = true, some = true;
    for (Eigen::Index r = 0; r < A_.rows(); ++r) {
      Interval s(0.0, 0.0);
      for (std::size_t i = 0; i < axes_.size(); ++i)
        s += point_interval(A_(r, static_cast<Eigen::Index>(i))) *
             Interval(lo[axes_[i]], hi[axes_[i]]);
      // The point test sums in floating point: a margin of its rounding on both sides.
      const Real slack = 4 * static_cast<Real>(axes_.size() + 1) *
                         std::numeric_limits<Real>::epsilon() *
                         (std::abs(s.lower()) + std::abs(s.upper()) + std::abs(b_(r)));
      all = all && s.upper() <= b_(r) - slack;
      some = some && s.lower() <= b_(r) + slack;
    }
    return indicator_range(all, some);
  }

 private:
  std::vector<Index> axes_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

class Predicate final : public StateSet {
 public:
  Predicate(std::shared_ptr<const Expression> e, Index dimension, std::string label)
      : e_(std::move(e)),
        vars_(static_cast<std::size_t>(dimension) + 1),
        label_(std::move(label)) {}
  bool inside(const Real* x, Index k) const {
    for (std::size_t i = 0; i + 1 < vars_.size(); ++i)
      vars_[i] = x[i];
    vars_.back() = static_cast<Real>(k);
    const Real v = e_->evaluate(vars_);
    // NaN is neither true nor false: a membership decided by accident is an error.
    if (std::isnan(v)) {
      std::ostringstream point;
      for (std::size_t i = 0; i + 1 < vars_.size(); ++i)
        point << (i ? ", " : "") << e_->variables()[i] << " = " << round_trip(x[i]);
      REACH_THROW(ModelError, "set " << label_ << ": the expression '" << e_->text()
                                     << "' is NaN at (" << point.str() << ") at step " << k
                                     << "; it must be 0 (outside) or nonzero (inside) everywhere");
    }
    return v != 0;
  }
  Real covering(const Real* x, Index, Index k) const override { return inside(x, k) ? 1.0 : 0.0; }
  bool contains(const Real* x, Index, Index k, const SetDraw&) const override {
    return inside(x, k);
  }
  bool depends_on_step() const override { return e_->uses("k"); }
  Range covering_range(const Real* lo, const Real* hi, Index, Index k) const override {
    std::vector<Real> vlo(lo, lo + vars_.size() - 1), vhi(hi, hi + vars_.size() - 1);
    vlo.push_back(static_cast<Real>(k));
    vhi.push_back(static_cast<Real>(k));
    const auto [a, b] = e_->bounds(vlo, vhi);
    return indicator_range(a > 0 || b < 0, !(a == 0 && b == 0));
  }

 private:
  std::shared_ptr<const Expression> e_;
  mutable std::vector<Real> vars_;
  std::string label_;
};

class Constant final : public StateSet {
 public:
  explicit Constant(bool all) : all_(all) {}
  Real covering(const Real*, Index, Index) const override { return all_ ? 1.0 : 0.0; }
  bool contains(const Real*, Index, Index, const SetDraw&) const override { return all_; }
  Range covering_range(const Real*, const Real*, Index, Index) const override {
    return indicator_range(all_, all_);
  }

 private:
  bool all_;
};

class Modes final : public StateSet {
 public:
  explicit Modes(std::vector<Index> modes) : modes_(std::move(modes)) {}
  bool inside(Index q) const { return std::find(modes_.begin(), modes_.end(), q) != modes_.end(); }
  Real covering(const Real*, Index q, Index) const override { return inside(q) ? 1.0 : 0.0; }
  bool contains(const Real*, Index q, Index, const SetDraw&) const override { return inside(q); }
  Range covering_range(const Real*, const Real*, Index q, Index) const override {
    return indicator_range(inside(q), inside(q));
  }

 private:
  std::vector<Index> modes_;
};

class RandomBall final : public StateSet {
 public:
  RandomBall(Index id, std::vector<Index> axes, RandomCenter center, Real radius, Index samples,
             std::uint64_t seed)
      : id_(id),
        axes_(std::move(axes)),
        center_(std::move(center)),
        radius_(radius),
        samples_(samples) {
    if (samples_ > 0) {
      // Fixed draws per step for the sampled covering function (seeded, reproducible).
      std::mt19937_64 rng(seed);
      const Index steps = static_cast<Index>(std::max(center_.mean.size(), center_.sigma.size()));
      draws_.resize(static_cast<std::size_t>(steps));
      for (Index k = 0; k < steps; ++k) {
        auto& dk = draws_[static_cast<std::size_t>(k)];
        std::vector<Real> c;
        for (Index s = 0; s < samples_; ++s) {
          draw_center(k, rng, c);
          dk.insert(dk.end(), c.begin(), c.end());
        }
      }
    }
  }
  const std::vector<Real>& mean(Index k) const {
    return center_.mean[static_cast<std::size_t>(
        std::min<Index>(k, static_cast<Index>(center_.mean.size()) - 1))];
  }
  Real sigma(Index k) const {
    return center_.sigma[static_cast<std::size_t>(
        std::min<Index>(k, static_cast<Index>(center_.sigma.size()) - 1))];
  }
  void draw_center(Index k, std::mt19937_64& rng, std::vector<Real>& c) const {
    c = mean(k);
    const Real s = sigma(k);
    for (auto& v : c)
      v += s * standard_normal(rng);
  }
  Real covering(const Real* x, Index, Index k) const override {
    const std::size_t d = axes_.size();
    if (samples_ > 0) {
      const auto& dk = draws_[static_cast<std::size_t>(
          std::min<Index>(k, static_cast<Index>(draws_.size()) - 1))];
      Index hits = 0;
      for (Index s = 0; s < samples_; ++s) {
        Real r2 = 0;
        for (std::size_t i = 0; i < d; ++i) {
          const Real diff = x[axes_[i]] - dk[static_cast<std::size_t>(s) * d + i];
          r2 += diff * diff;
        }
        hits += r2 <= radius_ * radius_;
      }
      return static_cast<Real>(hits) / static_cast<Real>(samples_);
    }
    const auto& m = mean(k);
    if (sigma(k) > 0 && d == 1)  // |x - m| itself, not the square root of its rounded square
      return detail::ball_probability(1, std::abs(x[axes_[0]] - m[0]), radius_, sigma(k));
    Real dist2 = 0;
    for (std::size_t i = 0; i < d; ++i) {
      const Real diff = x[axes_[i]] - m[i];
      dist2 += diff * diff;
    }
    if (sigma(k) == 0) return dist2 <= radius_ * radius_ ? 1.0 : 0.0;
    return detail::ball_probability(static_cast<Index>(d), std::sqrt(dist2), radius_, sigma(k));
  }
  // P(|x - c| <= r) at a squared distance known to lie in [dist2_lo, dist2_hi], on the side
  // `low` asks for: the square root rounded outward keeps the bound (decreasing in distance).
  Real covering_bound(Real dist2, Index k, bool low) const {
    const Real root = std::sqrt(std::max<Real>(0, dist2));
    const Real dist = low ? std::nextafter(root, std::numeric_limits<Real>::infinity())
                          : std::nextafter(root, Real{0});
    return detail::ball_probability(static_cast<Index>(axes_.size()), dist, radius_, sigma(k));
  }
  // Exact extremes over the box: at its farthest point from the mean (minimum) and its nearest
  // (maximum), the CDF's own error covered by kRandomBallSlack. A sampled covering function has
  // no such bound.
  Range covering_range(const Real* lo, const Real* hi, Index, Index k) const override {
    if (samples_ > 0) return std::nullopt;
    const auto [near, far] = distance2_range(axes_, mean(k), lo, hi);
    if (sigma(k) == 0) {
      const Interval exact_r2 = boost::numeric::square(Interval(radius_));
      bool point = true;
      for (Index a : axes_)
        point = point && lo[a] == hi[a];
      return indicator_range(
          far.upper() <= exact_r2.lower(),
          point ? near.lower() <= exact_r2.upper() : near.lower() < exact_r2.upper());
    }
    constexpr Real kRandomBallSlack = 1e-13;
    return std::pair<Real, Real>{
        std::max<Real>(0, covering_bound(far.upper(), k, true) - kRandomBallSlack),
        std::min<Real>(1, covering_bound(near.lower(), k, false) + kRandomBallSlack)};
  }
  bool contains(const Real* x, Index, Index, const SetDraw& draw) const override {
    const auto& c = draw[static_cast<std::size_t>(id_)];
    Real r2 = 0;
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      const Real diff = x[axes_[i]] - c[i];
      r2 += diff * diff;
    }
    return r2 <= radius_ * radius_;
  }
  void sample(Index k, std::mt19937_64& rng, SetDraw& draw) const override {
    if (draw.size() <= static_cast<std::size_t>(id_))
      draw.resize(static_cast<std::size_t>(id_) + 1);
    draw_center(k, rng, draw[static_cast<std::size_t>(id_)]);
  }
  bool is_random() const override { return true; }
  bool depends_on_step() const override {
    return center_.mean.size() > 1 || center_.sigma.size() > 1;
  }
  void collect_random_leaves(std::vector<Index>& ids) const override { ids.push_back(id_); }
  Real covering_standard_error() const override {
    return samples_ > 0 ? 0.5 / std::sqrt(static_cast<Real>(samples_)) : 0.0;
  }

 private:
  Index id_;
  std::vector<Index> axes_;
  RandomCenter center_;
  Real radius_;
  Index samples_;
  std::vector<std::vector<Real>> draws_;
};

}  // namespace

StateSetPtr make_box(std::vector<Index> axes, std::vector<Real> lo, std::vector<Real> hi) {
  REACH_THROW_UNLESS(axes.size() == lo.size() && lo.size() == hi.size(), ModelError,
                     "box: axes, lo and hi differ in length");
  for (std::size_t i = 0; i < lo.size(); ++i)
    REACH_THROW_UNLESS(lo[i] <= hi[i], ModelError,
                       "box: lo[" << i << "] = " << lo[i] << " > hi[" << i << "] = " << hi[i]);
  return std::make_shared<Box>(std::move(axes), std::move(lo), std::move(hi));
}
StateSetPtr make_ball(std::vector<Index> axes, std::vector<Real> center, Real radius) {
  REACH_THROW_UNLESS(axes.size() == center.size(), ModelError, "ball: center has the wrong size");
  REACH_THROW_UNLESS(radius >= 0, ModelError, "ball: radius must be >= 0, got " << radius);
  return std::make_shared<Ball>(std::move(axes), std::move(center), radius);
}
StateSetPtr make_polytope(std::vector<Index> axes, Eigen::MatrixXd A, Eigen::VectorXd b) {
  REACH_THROW_UNLESS(A.cols() == static_cast<Eigen::Index>(axes.size()) && A.rows() == b.size(),
                     ModelError, "polytope: A must be #constraints x #axes and b #constraints");
  return std::make_shared<Polytope>(std::move(axes), std::move(A), std::move(b));
}
StateSetPtr make_predicate(std::shared_ptr<const Expression> predicate, Index dimension,
                           std::string label) {
  return std::make_shared<Predicate>(std::move(predicate), dimension, std::move(label));
}
StateSetPtr make_everything() {
  return std::make_shared<Constant>(true);
}
StateSetPtr make_nothing() {
  return std::make_shared<Constant>(false);
}
StateSetPtr make_modes(std::vector<Index> modes) {
  return std::make_shared<Modes>(std::move(modes));
}
RandomCenter RandomCenter::random_walk(std::vector<Real> start, std::vector<Real> drift, Real sigma,
                                       Index horizon) {
  REACH_THROW_UNLESS(start.size() == drift.size(), ModelError,
                     "random walk: start and drift differ in length");
  RandomCenter c;
  for (Index k = 0; k <= horizon; ++k) {
    std::vector<Real> m = start;
    for (std::size_t i = 0; i < m.size(); ++i)
      m[i] += static_cast<Real>(k) * drift[i];
    c.mean.push_back(std::move(m));
    c.sigma.push_back(sigma * std::sqrt(static_cast<Real>(k)));
  }
  return c;
}

StateSetPtr make_random_ball(Index leaf_id, std::vector<Index> axes, RandomCenter center,
                             Real radius, Index samples, std::uint64_t seed) {
  REACH_THROW_UNLESS(!center.mean.empty() && !center.sigma.empty(), ModelError,
                     "random ball: the center needs a mean and a sigma");
  for (const auto& m : center.mean)
    REACH_THROW_UNLESS(
        m.size() == axes.size(), ModelError,
        "random ball: mean has " << m.size() << " entries for " << axes.size() << " axes");
  for (Real s : center.sigma)
    REACH_THROW_UNLESS(s >= 0 && std::isfinite(s), ModelError,
                       "random ball: sigma must be >= 0, got " << s);
  REACH_THROW_UNLESS(radius >= 0, ModelError, "random ball: radius must be >= 0, got " << radius);
  return std::make_shared<RandomBall>(leaf_id, std::move(axes), std::move(center), radius, samples,
                                      seed);
}

}  // namespace reach
