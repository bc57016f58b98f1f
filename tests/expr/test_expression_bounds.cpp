// SPDX-License-Identifier: Apache-2.0
// Expression::bounds, interval arithmetic over the compiled expression: the reference is the
// point evaluation itself (muparser's Eval) at random points of the box, its corners and its
// center, which must all lie within the bounds; a point box must enclose the point value
// tightly; and what has no sound interval form must be refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "reach/expr/expression.h"

using namespace reach;

namespace {

// Checks enclosure at 2000 random points, the corners and the center of random boxes.
void check_encloses(const std::string& text, const std::vector<std::string>& vars,
                    const std::vector<std::pair<double, double>>& domain) {
  INFO(text);
  Expression e(text, vars);
  std::mt19937_64 rng(17);
  const std::size_t d = vars.size();
  for (int box = 0; box < 40; ++box) {
    std::vector<double> lo(d), hi(d);
    for (std::size_t i = 0; i < d; ++i) {
      std::uniform_real_distribution<double> u(domain[i].first, domain[i].second);
      double a = u(rng), b = u(rng);
      if (box % 5 == 0) b = a;  // point boxes too
      lo[i] = std::min(a, b);
      hi[i] = std::max(a, b);
    }
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const auto enclosure = e.bounds(lo, hi);
    const double blo = enclosure.first, bhi = enclosure.second;
    REQUIRE(blo <= bhi);
    std::vector<double> x(d);
    auto check = [&] {
      const double v = e.evaluate(x);
      INFO("value " << v << " bounds [" << blo << ", " << bhi << "]");
      REQUIRE(v >= blo);
      REQUIRE(v <= bhi);
    };
    for (int corner = 0; corner < (1 << d); ++corner) {
      for (std::size_t i = 0; i < d; ++i)
        x[i] = (corner >> i) & 1 ? hi[i] : lo[i];
      check();
    }
    for (int s = 0; s < 50; ++s) {
      for (std::size_t i = 0; i < d; ++i)
        x[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
      check();
    }
    if (box % 5 == 0) {
      // A point box: the enclosure is within a few ulps of the value.
      for (std::size_t i = 0; i < d; ++i)
        x[i] = lo[i];
      const double v = e.evaluate(x);
      REQUIRE(bhi - blo <= 1e-12 * (1 + std::abs(v)));
    }
  }
}

}  // namespace

TEST_CASE("Interval bounds of expressions enclose every point value", "[expr][bounds]") {
  const std::vector<std::string> xy = {"x", "y"};
  const std::vector<std::pair<double, double>> box = {{-2, 2}, {-1.5, 3}};
  for (const char* text : {"x + 2*y - 1",
                           "x*y",
                           "x^2 - y^3 + x^4",
                           "3*x^2",
                           "-(x + 1)*y",
                           "sin(x) + cos(y)",
                           "exp(x) - exp(-y)",
                           "tanh(x*y)",
                           "abs(x) - abs(y)",
                           "min(x, y, 0.5)",
                           "max(x, y) + sum(x, y, 1)",
                           "avg(x, y)",
                           "x < 0.5 ? -x : sin(y)",
                           "(x > y) + (x <= 1) * 2",
                           "x != y",
                           "x < 1 && y > 0",
                           "x > 1 || y < 0",
                           "atan(x) + asinh(y)",
                           "x / (y + 3)",
                           "sign(x) + rint(y)",
                           "sinh(x) - cosh(y)",
                           "x - 0.2*sin(x) + 0.1*y"})
    check_encloses(text, xy, box);
  // Functions whose domain must hold over the box.
  const std::vector<std::pair<double, double>> positive = {{0.1, 4}, {0.2, 0.9}};
  for (const char* text : {"sqrt(x) + log(y)", "ln(x) * log10(x) - log2(y)", "x^y",
                           "asin(y) + acos(y) + atanh(y)", "acosh(x + 1)", "x^2.5"})
    check_encloses(text, xy, positive);
}

TEST_CASE("Interval bounds are tight where interval arithmetic is exact", "[expr][bounds]") {
  Expression e("2*x + 3*y - 1", {"x", "y"});
  const auto [lo, hi] = e.bounds(std::vector<double>{0, 1}, std::vector<double>{1, 2});
  // Hand: 2 [0, 1] + 3 [1, 2] - 1 = [2, 7].
  REQUIRE(lo == Approx(2).margin(1e-14));
  REQUIRE(hi == Approx(7).margin(1e-14));
  Expression sq("x^2", {"x"});
  const auto [a, b] = sq.bounds(std::vector<double>{-1}, std::vector<double>{2});
  REQUIRE(a == 0);  // an even power of a range spanning 0
  REQUIRE(b == Approx(4).margin(1e-14));
  Expression c("x < 0 ? 1 : 2", {"x"});
  REQUIRE(c.bounds(std::vector<double>{-2}, std::vector<double>{-1}) ==
          std::pair<double, double>{1, 1});
  REQUIRE(c.bounds(std::vector<double>{1}, std::vector<double>{2}) ==
          std::pair<double, double>{2, 2});
  REQUIRE(c.bounds(std::vector<double>{-1}, std::vector<double>{1}) ==
          std::pair<double, double>{1, 2});
}

TEST_CASE("Expressions without a sound interval form over the box are refused", "[expr][bounds]") {
  Expression l("log(x)", {"x"});
  REQUIRE_THROWS_AS(l.bounds(std::vector<double>{-1}, std::vector<double>{1}), UnsupportedError);
  Expression s("sqrt(x)", {"x"});
  REQUIRE_THROWS_WITH(s.bounds(std::vector<double>{-1}, std::vector<double>{1}),
                      Catch::Contains("sqrt of a range outside [0, inf)"));
  Expression p("x^0.5", {"x"});
  REQUIRE_THROWS_AS(p.bounds(std::vector<double>{-1}, std::vector<double>{1}), UnsupportedError);
  // A division by a range holding 0 is the whole line: sound, infinite ends.
  Expression d("1/x", {"x"});
  const auto [a, b] = d.bounds(std::vector<double>{-1}, std::vector<double>{1});
  REQUIRE(std::isinf(a));
  REQUIRE(std::isinf(b));
}

// Issue 30, item 15: muparser accepts, and this library used to pass on, text that silently means
// something else: a NUL ends the text, '=' assigns to the variable slot, and "a, b" is two
// expressions of which only the last is used. Each is refused with its 0-based position.
TEST_CASE("Expressions refuse NUL characters assignments and the comma operator",
          "[expr][errors]") {
  const std::vector<std::string> xy = {"x", "y"};
  const auto refused_at = [&](const std::string& text, int position, const std::string& says) {
    INFO(text);
    try {
      Expression e(text, xy);
      FAIL("accepted \"" << text << "\"");
    } catch (const ExpressionError& e) {
      CHECK(e.position() == position);
      CHECK_THAT(e.what(), Catch::Contains(says));
    }
  };
  refused_at(std::string("x\0+zzz", 6), 1, "a NUL character at position 1");
  refused_at("(x = 0.9) > 0.8", 3, "'=' at position 3 is an assignment");
  refused_at("x = y = 1", 2, "'=' at position 2 is an assignment");
  refused_at("x += 1", 2, "'+=' at position 2 is an assignment");
  refused_at("y*=2", 1, "'*=' at position 1 is an assignment");
  refused_at("x, y", 1, "the comma at position 1 separates two expressions");
  refused_at("x < 1 ? x : y, 2", 13, "the comma at position 13");
  // Comparisons and function arguments are not assignments or comma operators.
  for (const char* ok : {"x == y", "x <= y", "x >= y", "x != y", "min(x, y)", "max(x, min(y, 1))"})
    CHECK_NOTHROW(Expression(ok, xy));
}

// `reach check` does not evaluate the dynamics at every cell, so what is non-finite for every
// value of the variables is refused when the expression is compiled: a folded constant that is
// inf or NaN (muparser folds 10^400 to inf, log(-1) to NaN) and a division by the constant 0.
TEST_CASE("Expressions refuse parts that are non-finite for every value of the variables",
          "[expr][errors]") {
  const std::vector<std::string> xy = {"x", "y"};
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {"x/0", "a division by zero"},
           {"(x + y)/(2 - 2)", "a division by zero"},
           {"log(-1)", "a constant part is NaN"},
           {"x + sqrt(-1)", "a constant part is NaN"},
           {"10^400", "a constant part is inf"},
           {"x*(1/0)", "a constant part is inf"},
           {"x < 0 ? 1 : 0/0", "a constant part is NaN"}}) {
    INFO(text);
    CHECK_THROWS_WITH(Expression(text, xy), Catch::Contains(says));
  }
  // Finite constants, and divisions by what is zero only somewhere, are left to the evaluation.
  for (const char* ok : {"x/y", "1/(x - 1)", "log(x)", "10^300", "x^-1", "x/1e-300"})
    CHECK_NOTHROW(Expression(ok, xy));
}

// Issue 30 review: muparser could not read 1e400 and called it "unknown name '1e400'", and
// "T++" (a sign with nothing after it) got its "Internal error". Positions are 0-based, counted
// by hand; the limits are those of IEEE 754 binary64 (largest 1.797...e308, smallest 4.9e-324).
TEST_CASE("Expressions name numbers outside a double and dangling operators", "[expr][errors]") {
  const std::vector<std::string> tx = {"T", "x"};
  const auto refused_at = [&](const std::string& text, int position, const std::string& says) {
    INFO(text);
    try {
      Expression e(text, tx);
      FAIL("accepted \"" << text << "\"");
    } catch (const ExpressionError& e) {
      CHECK(e.position() == position);
      CHECK_THAT(e.what(), Catch::Contains(says));
    }
  };
  refused_at("1e400", 0, "the number '1e400' at position 0 overflows a double");
  refused_at("-1e400*T", 1, "the number '1e400' at position 1 overflows a double");
  refused_at("T^1E400", 2, "the number '1E400' at position 2 overflows");
  refused_at("(T>1e+400)*T", 3, "the number '1e+400' at position 3 overflows");
  refused_at("2e308", 0, "largest is about 1.8e308");
  refused_at(".5e999 + T", 0, "the number '.5e999' at position 0 overflows");
  refused_at("T*1e-400", 2, "the number '1e-400' at position 2 is below the smallest");
  refused_at("T++", 2, "'+' at position 2 has no operand after it");
  refused_at("T+-", 2, "'-' at position 2 has no operand after it");
  refused_at("T^- ", 2, "'-' at position 2 has no operand after it");
  refused_at("-", 0, "'-' at position 0 has no operand after it");
  refused_at("T&&+", 3, "'+' at position 3 has no operand after it");
  refused_at("T++", 2, "there is no ++ or -- operator");
  // Numbers a double holds, names with digits, and signs with an operand are accepted.
  for (const char* ok : {"1e308*T", "T*1e-310", "T*0e-999", "x1e400 + T", "T++1", "T--1",
                         "1.7976931348623157e308", "T_2e999"}) {
    INFO(ok);
    CHECK_NOTHROW(Expression(ok, {"T", "x", "x1e400", "T_2e999"}));
  }
}
