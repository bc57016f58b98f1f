// SPDX-License-Identifier: Apache-2.0
// The sparse builder's per-axis list tables (src/model/axis_list_table.h): a kernel built through
// them must be the one the row-by-row path builds, to the last bit. The reference is the same
// model with dynamics that hide which axes they read (Dynamics::depends_on left at its default,
// true), so that the tables would hold a list per row and the builder computes every row's mean.
#include <catch2/catch.hpp>

#include "../../libreach/src/model/axis_list_table.h"
#include "reach/model/grid_model.h"

using namespace reach;

namespace {

class Opaque final : public Dynamics {
 public:
  explicit Opaque(std::shared_ptr<const Dynamics> f) : f_(std::move(f)) {}
  void apply(const Real* x, const Real* u, Real* out) const override { f_->apply(x, u, out); }
  Index state_dimension() const override { return f_->state_dimension(); }
  Index input_dimension() const override { return f_->input_dimension(); }
  std::unique_ptr<Dynamics> clone() const override {
    return std::make_unique<Opaque>(std::shared_ptr<const Dynamics>(f_->clone()));
  }

 private:
  std::shared_ptr<const Dynamics> f_;
};

GridModel opaque(GridModel m) {
  for (auto& mode : m.modes)
    mode.dynamics = std::make_shared<Opaque>(mode.dynamics);
  return m;
}

ActionSpace pan_tilt_inputs(double step) {
  Eigen::MatrixXd u(9, 2);
  std::vector<std::string> labels;
  for (int i = 0; i < 9; ++i) {
    u(i, 0) = (i / 3 - 1) * step;
    u(i, 1) = (i % 3 - 1) * step;
    labels.push_back("u" + std::to_string(i));
  }
  return ActionSpace::from_list(labels, {"u_pan", "u_tilt"}, u);
}

// The camera model's shape (paper eq. (9)): x' = x + u + w on pan x tilt x zoom, saturating.
GridModel camera_like(double variance, double truncation, Index pans = 12, Index tilts = 8) {
  const double h = 0.0262;
  Grid grid({Axis::cells("pan", -1.0, -1.0 + static_cast<double>(pans) * h, pans),
             Axis::cells("tilt", 0.6, 0.6 + static_cast<double>(tilts) * h, tilts),
             Axis::cells("zoom", 1.0, 2.0, 1)});
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 2);
  B(0, 0) = B(1, 1) = 1;
  auto f =
      std::make_shared<AffineDynamics>(Eigen::Matrix3d::Identity(), B, Eigen::Vector3d::Zero());
  return GridModel{grid,
                   {Boundary::Saturate, Boundary::Saturate, Boundary::Saturate},
                   {ModeModel{"camera", f, GaussianNoise{Eigen::Vector3d::Constant(variance)}}},
                   pan_tilt_inputs(h),
                   {},
                   truncation};
}

// Each axis on its own but with every boundary kind, a drift, wide noise and a truncation that
// drops entries; the second axis reads the first (a list per (x, y) pair there).
GridModel mixed_affine() {
  Grid grid({Axis::cells("x", 0, 2, 9), Axis::cells("y", -1, 1, 7), Axis::cells("phi", 0, 6, 5)});
  Eigen::Matrix3d A;
  A << 0.9, 0, 0, 0.2, 1, 0, 0, 0, 1;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 2);
  B(0, 0) = 0.5;
  B(1, 1) = -0.3;
  B(2, 0) = 1.1;
  auto f = std::make_shared<AffineDynamics>(A, B, Eigen::Vector3d(0.05, 0, -0.2));
  return GridModel{grid,
                   {Boundary::Absorb, Boundary::Saturate, Boundary::Periodic},
                   {ModeModel{"m", f, GaussianNoise{Eigen::Vector3d(0.08, 0.05, 0.6)}}},
                   pan_tilt_inputs(0.4),
                   {},
                   1e-6};
}

// Two modes: expressions with uniform noise, and affine dynamics with Gaussian noise, switching
// by a constant and by an expression of the state.
GridModel hybrid() {
  Grid grid({Axis::cells("x", 0, 2, 16), Axis::cells("y", 0, 1, 12)});
  auto slow = std::make_shared<ExpressionDynamics>(
      std::vector<std::string>{"0.9 * x + 0.1 * u_pan", "y - 0.2 * u_tilt"},
      std::vector<std::string>{"x", "y"}, std::vector<std::string>{"u_pan", "u_tilt"});
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(2, 2);
  B(0, 0) = 1;
  auto fast =
      std::make_shared<AffineDynamics>(Eigen::Matrix2d::Identity(), B, Eigen::Vector2d(0.1, 0.0));
  GridModel m{grid,
              {Boundary::Saturate, Boundary::Absorb},
              {ModeModel{"slow", slow,
                         UniformNoise{Eigen::Vector2d(-0.15, -0.1), Eigen::Vector2d(0.2, 0.1)}},
               ModeModel{"fast", fast, GaussianNoise{Eigen::Vector2d(0.2, 0.02)}}},
              pan_tilt_inputs(0.3),
              {},
              1e-9};
  std::vector<std::string> vars{"x", "y", "u_pan", "u_tilt"};
  m.switches.push_back(ModeSwitch{0, 1, Real{0.25}});
  m.switches.push_back(
      ModeSwitch{1, 0, std::make_shared<const Expression>("0.1 + 0.2 * x / 2", vars)});
  return m;
}

void require_same_kernel(const GridModel& model) {
  for (Index q = 0; q < model.num_modes(); ++q)  // the tables are used for every mode
    REQUIRE(detail::AxisListTable::build(model, q, detail::AxisListTable::list_limit(model)));
  const GridKernel tables = build_grid_kernel(model);
  const GridKernel rows = build_grid_kernel(opaque(model));
  const TransitionKernel& a = *tables.kernel;
  const TransitionKernel& b = *rows.kernel;
  REQUIRE(a.num_rows() == b.num_rows());
  REQUIRE(a.num_nonzeros() == b.num_nonzeros());
  CHECK(std::ranges::equal(a.row_start(), b.row_start()));
  CHECK(std::ranges::equal(a.row_actions(), b.row_actions()));
  CHECK(std::ranges::equal(a.columns(), b.columns()));
  CHECK(std::ranges::equal(a.values(), b.values()));  // exactly, not to a tolerance
  CHECK(tables.report.max_row_dropped == rows.report.max_row_dropped);
  CHECK(tables.report.total_dropped == rows.report.total_dropped);
  CHECK(tables.report.dropped_entries == rows.report.dropped_entries);
  CHECK(tables.report.max_row_absorbed == rows.report.max_row_absorbed);
  // The nonzero estimate reads the same tables: the same counts.
  const NonzeroEstimate e_tables = estimate_nonzeros(model),
                        e_rows = estimate_nonzeros(opaque(model));
  CHECK(e_tables.nonzeros == e_rows.nonzeros);
  CHECK(e_tables.exact == e_rows.exact);
}

}  // namespace

TEST_CASE("a kernel built from per-axis list tables is the row-by-row kernel, bit for bit",
          "[model][kernel]") {
  SECTION("the camera model's shape, nearly deterministic") {
    require_same_kernel(camera_like(1e-6, 1e-12));
  }
  SECTION("the camera model's shape, noise of a cell") {
    require_same_kernel(camera_like(7e-4, 0));
  }
  SECTION("every boundary, coupled axes, truncated") {
    require_same_kernel(mixed_affine());
  }
  SECTION("more rows than the estimate samples") {
    const GridModel big = camera_like(3e-4, 1e-9, 40, 30);  // 10 800 rows, 4096 sampled
    REQUIRE_FALSE(estimate_nonzeros(big).exact);
    require_same_kernel(big);
  }
  SECTION("two modes, expressions and uniform noise") {
    require_same_kernel(hybrid());
  }
}

TEST_CASE("list tables are built only when far fewer lists than rows are needed",
          "[model][kernel]") {
  const GridModel camera = camera_like(1e-6, 1e-12);
  const double rows = static_cast<double>(camera.num_states() * camera.actions.size());
  // (12 + 8 + 1) cells x 9 actions = 189 lists for 864 rows.
  CHECK(detail::AxisListTable::build(camera, 0, 189).has_value());
  CHECK_FALSE(detail::AxisListTable::build(camera, 0, 188).has_value());
  // Opaque dynamics need a list per row and axis: 3 x 864.
  CHECK_FALSE(detail::AxisListTable::build(opaque(camera), 0, 3 * rows - 1).has_value());
  CHECK(detail::AxisListTable::list_limit(camera) == 0.25 * rows);
  // The tables hold the lists the rows need: pan cell 3, tilt cell 5, action 7 (+h, +h).
  const auto t = detail::AxisListTable::build(camera, 0, 1e6);
  REQUIRE(t.has_value());
  const Index cell[] = {3, 5, 0};
  std::vector<detail::Entry> expected;
  detail::axis_distribution(camera.grid.axis(0), Boundary::Saturate, camera.modes[0].noise, 0,
                            camera.grid.axis(0).center(3) + 0.0262, expected);
  const auto pan = t->list(0, 7, cell);
  CHECK(std::vector<detail::Entry>(pan.begin(), pan.end()) == expected);
  REQUIRE(pan.size() == 1);
  CHECK(pan[0].first == 4);
}
