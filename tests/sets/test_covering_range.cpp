// SPDX-License-Identifier: Apache-2.0
// StateSet::covering_range, the covering functions' bounds over an open cell that the interval
// abstraction uses: every set's covering function at random points of random boxes (and their
// corners, which no set boundary passes through) must lie within the range; the deterministic
// shapes' ranges are exact (checked by hand on boxes inside, across and outside); the random ball's
// ends are its covering function at the box's farthest and nearest points (a closed form: the
// noncentral chi-square CDF is decreasing in the distance); a sampled covering function has no
// range.
#include <catch2/catch.hpp>

#include <random>

#include "reach/sets/state_set.h"

using namespace reach;

namespace {

void check_range(const StateSet& set, const char* name, Index modes, Index steps) {
  INFO(name);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.5, 1.5), w(0, 0.6);
  for (int t = 0; t < 300; ++t) {
    double lo[2], hi[2];
    for (int i = 0; i < 2; ++i) {
      lo[i] = u(rng);
      hi[i] = lo[i] + (t % 9 == 0 ? 0.0 : w(rng));
    }
    const Index q = t % modes, k = t % steps;
    const auto r = set.covering_range(lo, hi, q, k);
    REQUIRE(r.has_value());
    REQUIRE(0 <= r->first);
    REQUIRE(r->first <= r->second);
    REQUIRE(r->second <= 1);
    double x[2];
    for (int s = 0; s < 40; ++s) {
      for (int i = 0; i < 2; ++i)
        x[i] = s < 4 ? ((s >> i) & 1 ? hi[i] : lo[i])
                     : std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
      const double p = set.covering(x, q, k);
      INFO("point (" << x[0] << ", " << x[1] << ") covering " << p << " range [" << r->first << ", "
                     << r->second << "]");
      REQUIRE(p >= r->first);
      REQUIRE(p <= r->second);
    }
  }
}

}  // namespace

TEST_CASE("Covering ranges hold the covering function over the box, for every built-in set",
          "[sets][bounds]") {
  const auto box = make_box({0, 1}, {-0.5, -0.2}, {0.4, 0.9});
  const auto ball = make_ball({0, 1}, {0.1, -0.3}, 0.7);
  Eigen::MatrixXd A(3, 2);
  A << 1, 1, -1, 0.5, 0, -1;
  const auto poly = make_polytope({0, 1}, A, Eigen::Vector3d(1, 0.8, 0.9));
  const auto pred =
      make_predicate(std::make_shared<const Expression>("x*x + sin(3*y) < 0.5 + 0.1*k",
                                                        std::vector<std::string>{"x", "y", "k"}),
                     2);
  const auto rb =
      make_random_ball(0, {0, 1}, RandomCenter::random_walk({0.2, 0.1}, {0.05, 0}, 0.3, 4), 0.5);
  const auto rb2 = make_random_ball(1, {0}, RandomCenter::random_walk({-0.3}, {0.1}, 0.2, 4), 0.4);
  const auto modes = make_modes({1});
  check_range(*box, "box", 1, 1);
  check_range(*ball, "ball", 1, 1);
  check_range(*poly, "polytope", 1, 1);
  check_range(*pred, "predicate", 1, 5);
  check_range(*rb, "random ball", 1, 5);
  check_range(*make_everything(), "everything", 1, 1);
  check_range(*make_nothing(), "nothing", 1, 1);
  check_range(*modes, "modes", 2, 1);
  check_range(*make_union({box, rb, rb2}), "union", 1, 5);
  check_range(*make_intersection({ball, rb, make_complement(rb2)}), "intersection", 1, 5);
  check_range(*make_complement(make_union({poly, modes})), "complement", 2, 1);
  check_range(*make_time_indexed({box, ball, rb}), "time-indexed", 1, 3);
}

TEST_CASE("Covering ranges of deterministic shapes are exact over cells", "[sets][bounds]") {
  const auto box = make_box({0}, {0.0}, {1.0});
  auto range = [&](const StateSetPtr& s, double a, double b) {
    const double lo[1] = {a}, hi[1] = {b};
    return *s->covering_range(lo, hi, 0, 0);
  };
  using P = std::pair<double, double>;
  REQUIRE(range(box, 0.0, 0.25) == P{1, 1});   // inside, touching the closed edge
  REQUIRE(range(box, 0.75, 1.25) == P{0, 1});  // across
  REQUIRE(range(box, 1.0, 1.5) == P{0, 0});    // only its closure meets the box's closed edge
  REQUIRE(range(box, 1.0, 1.0) == P{1, 1});    // the edge point itself
  REQUIRE(range(box, 1.25, 1.5) == P{0, 0});   // outside
  REQUIRE(range(make_complement(box), 0.75, 1.25) == P{0, 1});
  REQUIRE(range(make_complement(box), 0.2, 0.3) == P{0, 0});
  const auto ball = make_ball({0}, {0.0}, 0.5);
  REQUIRE(range(ball, -0.25, 0.5) == P{1, 1});
  REQUIRE(range(ball, 0.25, 0.75) == P{0, 1});
  REQUIRE(range(ball, 0.6, 0.75) == P{0, 0});
}

TEST_CASE("A random ball's covering range is its covering at the nearest and farthest points",
          "[sets][bounds]") {
  const auto rb = make_random_ball(0, {0, 1}, RandomCenter{{{0.0, 0.0}}, {0.4}}, 0.5);
  const double lo[2] = {0.3, -0.2}, hi[2] = {0.7, 0.1};
  const auto r = *rb->covering_range(lo, hi, 0, 0);
  const double nearest[2] = {0.3, 0.0}, farthest[2] = {0.7, -0.2};
  REQUIRE(r.first == Approx(rb->covering(farthest, 0, 0)).margin(2e-13));
  REQUIRE(r.second == Approx(rb->covering(nearest, 0, 0)).margin(2e-13));
  REQUIRE(r.first <= rb->covering(farthest, 0, 0));
  REQUIRE(r.second >= rb->covering(nearest, 0, 0));
  const auto sampled =
      make_random_ball(1, {0, 1}, RandomCenter{{{0.0, 0.0}}, {0.4}}, 0.5, /*samples=*/1000);
  REQUIRE_FALSE(sampled->covering_range(lo, hi, 0, 0).has_value());
  REQUIRE_FALSE(make_union({sampled, rb})->covering_range(lo, hi, 0, 0).has_value());
}
