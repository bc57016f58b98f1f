// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the model-file readers: the input is up to three files separated by a
// line "---" (.tra, .lab, .sta), read as PRISM/Storm explicit files with tiny chunks on two
// threads, and as Matrix Market (kernel, row groups); its first line is also read as a
// property. Every bad input must end in one of libreach's own errors. An imported model of at
// most 200 states is then solved unbounded (reach its last label, sup and inf) with policy
// iteration and interval iteration, which must agree within their precision: a disagreement or
// a value outside [0, 1] is a finding too.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/interchange/property.h"
#include "reach/solve/unbounded.h"

namespace fs = std::filesystem;

namespace {

const fs::path& work_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("reach-fuzz-explicit-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

fs::path put(const std::string& name, std::string_view text) {
  fs::path p = work_dir() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(text.data(), static_cast<std::streamsize>(text.size()));
  return p;
}

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "finding: %s\n", what);
  std::abort();
}

template <class F>
void expect_only_reach_errors(F&& f) {
  try {
    f();
  } catch (const reach::Error&) {
  } catch (const std::bad_alloc&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "escaped exception: %s\n", e.what());
    finding("an exception that is not a reach::Error");
  }
}

void cross_check(const reach::LabelledModel& m) {
  const auto n = m.num_states();
  if (n > 200 || m.label_names.empty()) return;
  const auto& states = m.label_states.back();
  std::vector<reach::Real> target(static_cast<std::size_t>(n), 0);
  for (auto s : states)
    target[s] = 1;
  for (auto d : {reach::Direction::Sup, reach::Direction::Inf}) {
    auto p = reach::ReachAvoidProblem::reach(
                 m.kernel,
                 reach::CoveringSequence::constant(reach::CoveringFunction::dense(target)), 0, d)
                 .as_unbounded();
    reach::SolverSettings s;
    s.precision = 1e-8;
    s.max_iterations = 200000;
    reach::SolveResult pi, ii;
    try {
      pi = reach::PolicyIteration().solve(p, s);
      ii = reach::IntervalIteration().solve(p, s);
    } catch (const reach::UnsupportedError&) {
      return;  // too many iterations for a slowly mixing model: not a defect
    }
    for (reach::Index x = 0; x < n; ++x) {
      const double a = pi.value(0, x), b = ii.value(0, x);
      if (!(a >= 0 && a <= 1 && b >= 0 && b <= 1)) finding("a value outside [0, 1]");
      if (std::abs(a - b) > 1e-6) {
        std::fprintf(stderr, "state %lld: policy iteration %.17g, interval iteration %.17g\n",
                     static_cast<long long>(x), a, b);
        finding("the unbounded solvers disagree");
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  for (;;) {
    const auto at = input.find("\n---\n");
    if (at == std::string_view::npos || parts.size() == 2) {
      parts.push_back(input);
      break;
    }
    parts.push_back(input.substr(0, at + 1));
    input.remove_prefix(at + 5);
  }
  const fs::path tra = put("m.tra", parts[0]);
  const fs::path lab = parts.size() > 1 ? put("m.lab", parts[1]) : fs::path();
  const fs::path sta = parts.size() > 2 ? put("m.sta", parts[2]) : fs::path();
  expect_only_reach_errors([&] {
    reach::ExplicitImportOptions o;
    o.threads = 2;
    o.chunk_bytes = 1;  // the smallest chunks the reader allows (1 KiB)
    auto m = reach::read_explicit_model({tra, lab, sta}, o);
    cross_check(m);
  });
  if (parts.size() > 1)
    expect_only_reach_errors([&] { reach::read_matrix_market_model(tra, lab); });
  expect_only_reach_errors([&] {
    const auto nl = parts[0].find('\n');
    reach::parse_property(parts[0].substr(0, nl));
  });
  return 0;
}
