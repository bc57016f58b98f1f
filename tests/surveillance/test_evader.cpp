// SPDX-License-Identifier: Apache-2.0
// Evader model (eq. (10)) and its sampled marginals.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "reach/core/random.h"
#include "reach/surveillance/camera_geometry.h"
#include "reach/surveillance/evader.h"
#include "reach/surveillance/visibility.h"

using namespace reach;
using namespace reach::surveillance;

TEST_CASE("One unicycle step by hand", "[surveillance][evader]") {
  UnicycleModel m;
  // Heading 0 points along +y: (x, y) += (0, v dt); the heading turns by omega dt.
  EvaderState s = step(m, {1.0, 2.0, 0.0}, 0.4);
  CHECK(s.x == Approx(1.0));
  CHECK(s.y == Approx(2.0 + 0.24 * 0.25));
  CHECK(s.phi == Approx(0.1));
  s = step(m, {0, 0, M_PI / 2}, 0);
  CHECK(s.x == Approx(0.06));
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100000; ++i)
    REQUIRE(std::abs(sample_turn_rate(m, rng)) <= M_PI);
}

TEST_CASE("Marginals conserve mass and follow the closed-form mean path",
          "[surveillance][evader]") {
  UnicycleModel m;
  const EvaderState start{1.9, 2.0, 0.46};
  const Index N = 9, M = 40000;
  auto marg = evader_marginals(m, start, N, GroundGrid{}, M, 5);
  REQUIRE(marg.size() == 10);
  // phi_j ~ N(phi_0, j nu dt^2) (the truncation at 5 sigma is negligible), so
  // E[sin phi_j] = sin(phi_0) exp(-j nu dt^2 / 2): E[x_k] = x_0 + v dt sum_{j<k} of that.
  const double decay = std::exp(-m.turn_rate_variance * m.dt * m.dt / 2);
  double ex = start.x, ey = start.y;
  for (Index k = 0; k <= N; ++k) {
    double total = marg[static_cast<std::size_t>(k)].outside, vx = 0, vy = 0;
    for (std::size_t i = 0; i < marg[k].cells.size(); ++i) {
      total += marg[k].probability[i];
      vx += marg[k].probability[i] * std::pow(marg[k].center[i].x() - marg[k].mean.x(), 2);
      vy += marg[k].probability[i] * std::pow(marg[k].center[i].y() - marg[k].mean.y(), 2);
    }
    CHECK(total == Approx(1.0).epsilon(1e-12));
    // Standard error of the sample mean from the histogram's spread (+ cell width / sqrt 12).
    const double sx = std::sqrt((vx + 0.015 * 0.015 / 12) / M),
                 sy = std::sqrt((vy + 0.015 * 0.015 / 12) / M);
    INFO("k " << k << " mean (" << marg[k].mean.x() << ", " << marg[k].mean.y() << ") closed form ("
              << ex << ", " << ey << ")");
    CHECK(std::abs(marg[k].mean.x() - ex) <= 4 * sx + 1e-12);
    CHECK(std::abs(marg[k].mean.y() - ey) <= 4 * sy + 1e-12);
    const double f = std::pow(decay, static_cast<double>(k));
    ex += m.speed * m.dt * std::sin(start.phi) * f;
    ey += m.speed * m.dt * std::cos(start.phi) * f;
  }
  // The spread grows with k.
  CHECK(marg[9].cells.size() > marg[3].cells.size());
  CHECK(marg[0].cells.size() == 1);
}

TEST_CASE("Without turn-rate noise the marginal is the deterministic path",
          "[surveillance][evader]") {
  UnicycleModel m;
  m.turn_rate_variance = 0;
  GroundGrid g;
  auto marg = evader_marginals(m, {1.0, 1.0, 0.3}, 4, g, 100, 1);
  EvaderState s{1.0, 1.0, 0.3};
  for (Index k = 0; k <= 4; ++k) {
    REQUIRE(marg[static_cast<std::size_t>(k)].cells.size() == 1);
    CHECK(marg[k].cells[0] == g.cell_of(s.x, s.y));
    CHECK(marg[k].probability[0] == 1.0);
    s = step(m, s, 0);
  }
}

TEST_CASE("Sampled visibility against an independent brute-force estimate",
          "[surveillance][visibility]") {
  // Independent method: other trajectories (another seed), exact continuous positions, the disc
  // test done directly. The histogram moves each center to its cell center, which can change the
  // answer only for centers within half a cell diagonal of the disc's edge: that mass, counted
  // from the brute-force samples, is added to 4 standard errors.
  UnicycleModel m;
  CameraGeometry c;
  const EvaderState start{1.9, 2.0, 0.46};
  const Index M = 100000, N = 9;
  auto marg = evader_marginals(m, start, N, GroundGrid{}, M, 11);
  const double half_diagonal = 0.015 * std::sqrt(2.0) / 2;
  for (auto [pan, tilt] : {std::pair{-52.0, 40.0}, {-50.0, 40.0}, {-49.0, 42.0}, {-54.0, 37.0}}) {
    const Footprint f = footprint(c, pan * M_PI / 180, tilt * M_PI / 180);
    for (Index k : {3, 6, 9}) {
      std::mt19937_64 rng(99);
      Index hits = 0, ambiguous = 0;
      for (Index s = 0; s < M; ++s) {
        EvaderState e = start;
        for (Index j = 0; j < k; ++j)
          e = step(m, e, sample_turn_rate(m, rng));
        const double d = distance_to_footprint(f, {e.x, e.y});
        hits += d <= m.radius;
        ambiguous += std::abs(d - m.radius) <= half_diagonal;
      }
      const double p = static_cast<double>(hits) / M, se = std::sqrt(p * (1 - p) / M);
      const double q = visibility_probability(marg[static_cast<std::size_t>(k)], f, m.radius);
      INFO("pan " << pan << " tilt " << tilt << " k " << k << ": histogram " << q
                  << ", brute force " << p);
      CHECK(std::abs(q - p) <=
            4 * std::sqrt(2.0) * se + static_cast<double>(ambiguous) / M + 1e-12);
    }
  }
}

TEST_CASE("S1 ground coverage", "[surveillance][visibility]") {
  GroundGrid g;
  UnicycleModel m;
  m.turn_rate_variance = 0;
  // A deterministic evader: S1 is the indicator of its disc (at cell centers).
  auto a = evader_marginals(m, {1.0, 1.0, 0.0}, 0, g, 10, 1);
  auto cover = ground_coverage({&a[0]}, g, 0.06);
  const Eigen::Vector2d c = a[0].center[0];
  for (Index cell = 0; cell < g.nx() * g.ny(); cell += 37)
    CHECK(cover[static_cast<std::size_t>(cell)] ==
          ((g.center(cell) - c).norm() <= 0.06 ? 1.0 : 0.0));
  // Two independent random evaders: 1 - (1 - p1)(1 - p2) at every ground point.
  UnicycleModel r;
  auto e1 = evader_marginals(r, {1.0, 1.0, 0.0}, 6, g, 5000, 2);
  auto e2 = evader_marginals(r, {1.05, 1.0, 0.2}, 6, g, 5000, 3);
  auto p1 = ground_coverage({&e1[6]}, g, 0.06), p2 = ground_coverage({&e2[6]}, g, 0.06);
  auto both = ground_coverage({&e1[6], &e2[6]}, g, 0.06);
  double largest = 0;
  for (std::size_t i = 0; i < both.size(); ++i) {
    REQUIRE(both[i] == Approx(1 - (1 - p1[i]) * (1 - p2[i])).margin(1e-12));
    largest = std::max(largest, both[i]);
  }
  CHECK(largest > 0.1);
}

TEST_CASE("Marginal spread against an independent estimate", "[surveillance][evader]") {
  // Independent method: 10x more trajectories with another seed, exact positions. The variance of
  // a sample variance is about 2 var^2 / M for near-normal data; binning adds h^2 / 12.
  UnicycleModel m;
  const Index M = 20000;
  auto marg = evader_marginals(m, {1.9, 2.0, 0.46}, 9, GroundGrid{}, M, 21);
  std::mt19937_64 rng(77);
  const Index R = 10 * M;
  std::vector<double> xs(static_cast<std::size_t>(R)), ys(static_cast<std::size_t>(R));
  for (Index s = 0; s < R; ++s) {
    EvaderState e{1.9, 2.0, 0.46};
    for (int k = 0; k < 9; ++k)
      e = step(m, e, sample_turn_rate(m, rng));
    xs[static_cast<std::size_t>(s)] = e.x;
    ys[static_cast<std::size_t>(s)] = e.y;
  }
  auto variance = [](const std::vector<double>& v) {
    double mean = 0, sq = 0;
    for (double x : v)
      mean += x;
    mean /= static_cast<double>(v.size());
    for (double x : v)
      sq += (x - mean) * (x - mean);
    return sq / static_cast<double>(v.size());
  };
  const double vx_ref = variance(xs), vy_ref = variance(ys);
  double vx = 0, vy = 0;
  const Marginal& mk = marg[9];
  for (std::size_t i = 0; i < mk.cells.size(); ++i) {
    vx += mk.probability[i] * std::pow(mk.center[i].x() - mk.mean.x(), 2);
    vy += mk.probability[i] * std::pow(mk.center[i].y() - mk.mean.y(), 2);
  }
  const double bin = 0.015 * 0.015 / 12;
  INFO("var x " << vx << " vs " << vx_ref << ", var y " << vy << " vs " << vy_ref);
  CHECK(std::abs(vx - vx_ref) <= 4 * vx_ref * std::sqrt(2.0 / M) + bin);
  CHECK(std::abs(vy - vy_ref) <= 4 * vy_ref * std::sqrt(2.0 / M) + bin);
  CHECK(vx_ref > 1e-4);  // the spread is real, not a point mass
}

TEST_CASE("At k = 0 the evader is at its exact start, not its histogram cell's centre",
          "[surveillance][evader][visibility]") {
  // Issue 8, item 3: e2 at (2.0, 2.1) lies about 57 mm from the footprints of pan -55.47 deg,
  // tilt 37-42 deg, inside the 60 mm radius; its 0.015 m cell's centre (2.0025, 2.1075) does not.
  const CameraGeometry camera;
  const UnicycleModel m;
  const GroundGrid grid;
  const Eigen::Vector2d start(2.0, 2.1);
  const auto marginals = evader_marginals(m, {start.x(), start.y(), 0.0}, 1, grid, 1000, 3);
  const Eigen::Vector2d cell_centre = grid.center(grid.cell_of(start.x(), start.y()));
  Index disagreements = 0;
  for (double tilt = 37; tilt <= 42; tilt += 0.5) {
    const Footprint f = footprint(camera, -55.47 * M_PI / 180, tilt * M_PI / 180);
    const bool seen = disc_meets_footprint(f, start, m.radius);
    INFO("tilt " << tilt << ": distance " << distance_to_footprint(f, start));
    CHECK(visibility_probability(marginals[0], f, m.radius) == (seen ? 1.0 : 0.0));
    disagreements += seen != disc_meets_footprint(f, cell_centre, m.radius);
  }
  // The case is one where the cell centre gives the wrong answer (so this test fails without
  // the fix).
  CHECK(disagreements > 0);
}

TEST_CASE("Box-local counters give the dense histogram exactly, starts far out included",
          "[surveillance][evader]") {
  // evader_marginals counts in a box around the start (the reach v dt k, plus 3 sd of an
  // uncertain start) and lists what falls beyond it. The reference replays the same draws (the
  // order of evader.cpp: three start draws, then one turn rate per step) into counters over the
  // whole arena; the two must agree exactly. The start is 3 sd from the arena's left edge, so some
  // samples leave the arena and some stay in it beyond the box (both counted below).
  // The sampler carries each heading's sine and cosine by angle addition, with a series for
  // turns of at most 0.8 rad a step and std::sin and std::cos otherwise; the replay takes
  // std::sin of the summed heading (eq. (10), step()). Positions agree to a few ulp, so the
  // sample means are compared to 1e-14 m, and both kinds of turn are replayed: the default
  // model (|turn| <= pi dt = 0.785) and one whose turns reach pi.
  UnicycleModel wide;
  wide.dt = 0.5;
  wide.turn_rate_bound = 2 * M_PI;
  wide.turn_rate_variance = 2.0;
  for (const UnicycleModel& m : {UnicycleModel{}, wide}) {
    INFO("dt " << m.dt << ", turn-rate bound " << m.turn_rate_bound);
    GroundGrid g{0.0, 2.0, 0.0, 2.0, 0.01};
    const EvaderState start{0.3, 1.0, 0.7};
    const StartUncertainty sd{0.1, 0.3};
    const Index M = 5000, N = 4;
    for (CellPosition position : {CellPosition::Center, CellPosition::SampleMean}) {
      const auto marg = evader_marginals(m, start, N, g, M, 17, position, sd);
      std::mt19937_64 rng(17);
      const auto cells = static_cast<std::size_t>(g.nx() * g.ny());
      std::vector<std::vector<Index>> count(N + 1, std::vector<Index>(cells, 0));
      std::vector<std::vector<Eigen::Vector2d>> sum(
          N + 1, std::vector<Eigen::Vector2d>(cells, Eigen::Vector2d::Zero()));
      std::vector<Index> outside(N + 1, 0);
      Index beyond_box = 0;
      for (Index s = 0; s < M; ++s) {
        EvaderState e = start;
        e.x += sd.position_sd * normal_quantile(uniform_open01(rng));
        e.y += sd.position_sd * normal_quantile(uniform_open01(rng));
        e.phi += sd.heading_sd * normal_quantile(uniform_open01(rng));
        for (Index k = 0; k <= N; ++k) {
          if (k > 0) e = step(m, e, sample_turn_rate(m, rng));
          const Index c = g.cell_of(e.x, e.y);
          if (c < 0) {
            ++outside[static_cast<std::size_t>(k)];
            continue;
          }
          // The box reaches at most two cells past start +- reach.
          const double reach = m.speed * m.dt * static_cast<double>(k) + 3 * sd.position_sd;
          beyond_box +=
              std::max(std::abs(e.x - start.x), std::abs(e.y - start.y)) > reach + 2 * g.cell;
          ++count[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
          sum[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)] +=
              Eigen::Vector2d(e.x, e.y);
        }
      }
      for (Index k = 0; k <= N; ++k) {
        const auto& mk = marg[static_cast<std::size_t>(k)];
        INFO("step " << k);
        // (Probabilities are counts times 1/M, as evader_marginals computes them.)
        CHECK(mk.outside == static_cast<double>(outside[static_cast<std::size_t>(k)]) * (1.0 / M));
        std::size_t listed = 0;
        for (std::size_t c = 0; c < cells; ++c) {
          const Index n = count[static_cast<std::size_t>(k)][c];
          if (n == 0) continue;
          REQUIRE(listed < mk.cells.size());
          CHECK(mk.cells[listed] == static_cast<Index>(c));
          CHECK(mk.probability[listed] == static_cast<double>(n) * (1.0 / M));
          if (position == CellPosition::SampleMean)
            CHECK((mk.center[listed] - sum[static_cast<std::size_t>(k)][c] / static_cast<double>(n))
                      .norm() < 1e-14);
          ++listed;
        }
        CHECK(listed == mk.cells.size());
      }
      // Both rare paths were taken: P(|z| > 3) per coordinate puts about 1% of the starts beyond
      // the box, and 0.1% left of the arena.
      CHECK(beyond_box > 10);
      CHECK(outside[0] > 0);
    }
  }
}

TEST_CASE("Sobol trajectories: unbiased, and closer to the closed-form mean than pseudo-random",
          "[surveillance][evader][sobol]") {
  UnicycleModel m;
  const EvaderState start{1.9, 2.0, 0.46};
  const Index N = 9, M = 4096;
  // The closed-form mean path of the continuous model (first test case): E[x_k] = x_0 + v dt
  // sum_{j<k} sin(phi_0) c^j with c = exp(-nu dt^2 / 2).
  const double c = std::exp(-m.turn_rate_variance * m.dt * m.dt / 2);
  std::vector<Eigen::Vector2d> mean_path{{start.x, start.y}};
  for (Index k = 1; k <= N; ++k)
    mean_path.push_back(mean_path.back() +
                        m.speed * m.dt * std::pow(c, static_cast<double>(k - 1)) *
                            Eigen::Vector2d(std::sin(start.phi), std::cos(start.phi)));
  // Over 4 seeds (shifts), the squared error of the sample mean at each step: pseudo-random
  // trajectories have the Monte Carlo error var(x_k) / M; the Sobol points integrate the smooth
  // function x_k(turns) with an error of order log(M)^d / M. Measured (seeds 1-4): a ratio of
  // 1.2e-3. A ratio under 0.1 can only come from points that fill the space better than
  // independent draws; a bias would show as a ratio near or above 1.
  double pseudo = 0, sobol = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto a = evader_marginals(m, start, N, GroundGrid{}, M, seed);
    const auto b = evader_marginals(m, start, N, GroundGrid{}, M, seed, CellPosition::Center, {},
                                    SampleSequence::Sobol);
    for (Index k = 1; k <= N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      pseudo += (a[i].mean - mean_path[i]).squaredNorm();
      sobol += (b[i].mean - mean_path[i]).squaredNorm();
      double total = b[i].outside;
      for (double p : b[i].probability)
        total += p;
      CHECK(total == Approx(1.0).margin(1e-12));
    }
  }
  INFO("squared errors: pseudo " << pseudo << ", sobol " << sobol);
  CHECK(sobol < 0.1 * pseudo);
  // Same seed, same marginals; another seed, another shift.
  const auto b1 = evader_marginals(m, start, 3, GroundGrid{}, 256, 7, CellPosition::Center, {},
                                   SampleSequence::Sobol);
  const auto b2 = evader_marginals(m, start, 3, GroundGrid{}, 256, 7, CellPosition::Center, {},
                                   SampleSequence::Sobol);
  const auto b3 = evader_marginals(m, start, 3, GroundGrid{}, 256, 8, CellPosition::Center, {},
                                   SampleSequence::Sobol);
  CHECK(b1[3].probability == b2[3].probability);
  CHECK(b1[3].mean != b3[3].mean);
  // An uncertain start takes three more dimensions; the sequence has directions for 3667.
  CHECK_NOTHROW(evader_marginals(m, start, 3, GroundGrid{}, 64, 1, CellPosition::Center,
                                 {0.01, 0.05}, SampleSequence::Sobol));
  CHECK_THROWS_WITH(evader_marginals(m, start, kSobolMaxDimension - 2, GroundGrid{}, 1, 1,
                                     CellPosition::Center, {0.01, 0.05}, SampleSequence::Sobol),
                    Catch::Matchers::Contains("directions for 3667 draws per trajectory"));
}

TEST_CASE("Sobol trajectories: region masses closer to a large reference than pseudo-random",
          "[surveillance][evader][sobol]") {
  // docs/surveillance.md quotes these ratios. Reference: 10^6 pseudo-random trajectories (its own
  // variance is 4096 / 10^6 = 0.4% of that of a 4 096-trajectory estimate). Over 8 seeds, the
  // summed squared error of the masses of 10 x 10-cell squares (15 cm, a footprint's scale) at
  // steps 3, 6 and 9. Measured: Sobol / pseudo-random = 0.23 for 15 cm squares and 0.39 for
  // 6 cm squares. Equal errors (a ratio near 1) would mean the points fill the space no better
  // than independent draws.
  UnicycleModel m;
  const EvaderState start{1.9, 2.0, 0.46};
  const GroundGrid g;
  const auto ref = evader_marginals(m, start, 9, g, 1'000'000, 99);
  auto squared_error = [&](Index block, SampleSequence sequence) {
    auto masses = [&](const Marginal& mk) {
      std::map<Index, double> r;
      for (std::size_t i = 0; i < mk.cells.size(); ++i)
        r[mk.cells[i] / g.nx() / block * g.nx() + mk.cells[i] % g.nx() / block] +=
            mk.probability[i];
      return r;
    };
    double e = 0;
    for (std::uint64_t seed = 500; seed < 508; ++seed) {
      const auto a =
          evader_marginals(m, start, 9, g, 4096, seed, CellPosition::Center, {}, sequence);
      for (std::size_t k : {3, 6, 9}) {
        auto x = masses(a[k]), y = masses(ref[k]);
        for (const auto& [key, v] : y)
          e += (x[key] - v) * (x[key] - v);
        for (const auto& [key, v] : x)
          if (!y.contains(key)) e += v * v;
      }
    }
    return e;
  };
  for (Index block : {4, 10}) {
    const double ratio =
        squared_error(block, SampleSequence::Sobol) / squared_error(block, SampleSequence::Pseudo);
    INFO(block << " x " << block << " cells: ratio " << ratio);
    CHECK(ratio < (block == 10 ? 0.5 : 0.7));
  }
}
