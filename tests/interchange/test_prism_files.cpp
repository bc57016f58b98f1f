// SPDX-License-Identifier: Apache-2.0
// PRISM and Storm explicit files: the hand-checked tiny model, both dialects, the chunked
// reader against itself on one chunk and on many, every malformed file refused with its line
// and column (tests/interchange/bad/NAME.expected), and writing them back.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "../support/files.h"
#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;
using Catch::Matchers::Contains;

namespace {

fs::path fixture(const std::string& name) {
  return test::source_path("tests/interchange/fixtures/" + name);
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The same kernel, entry by entry (bitwise values).
void require_same_kernel(const TransitionKernel& a, const TransitionKernel& b) {
  REQUIRE(a.num_states() == b.num_states());
  REQUIRE(a.num_rows() == b.num_rows());
  REQUIRE(a.num_nonzeros() == b.num_nonzeros());
  CHECK(std::equal(a.row_group_start().begin(), a.row_group_start().end(),
                   b.row_group_start().begin()));
  CHECK(std::equal(a.row_start().begin(), a.row_start().end(), b.row_start().begin()));
  CHECK(std::equal(a.columns().begin(), a.columns().end(), b.columns().begin()));
  CHECK(std::equal(a.values().begin(), a.values().end(), b.values().begin()));
}

// A random MDP in PRISM's format with action names (rows of 1-4 successors, 1-3 choices).
std::string random_tra(Index n, unsigned seed, Index* rows_out = nullptr) {
  std::mt19937 gen(seed);
  std::ostringstream body;
  Index rows = 0, entries = 0;
  for (Index s = 0; s < n; ++s) {
    const int choices = 1 + static_cast<int>(gen() % 3);
    for (int c = 0; c < choices; ++c, ++rows) {
      const int succ = 1 + static_cast<int>(gen() % 4);
      std::vector<Index> targets;
      while (static_cast<int>(targets.size()) < succ) {
        Index t = static_cast<Index>(gen() % static_cast<unsigned>(n));
        if (std::find(targets.begin(), targets.end(), t) == targets.end()) targets.push_back(t);
      }
      // Probabilities k/succ with the last one taking the rest (exact in binary for succ 1, 2, 4).
      for (int i = 0; i < succ; ++i, ++entries) {
        const double p = succ == 3 ? (i < 2 ? 0.25 : 0.5) : 1.0 / succ;
        body << s << ' ' << c << ' ' << targets[static_cast<std::size_t>(i)] << ' ' << p << " act"
             << c << '\n';
      }
    }
  }
  if (rows_out) *rows_out = rows;
  return std::to_string(n) + " " + std::to_string(rows) + " " + std::to_string(entries) + "\n" +
         body.str();
}

}  // namespace

TEST_CASE("The tiny PRISM model reads as written", "[interchange][prism]") {
  ExplicitImportReport report;
  LabelledModel m = read_explicit_model({fixture("tiny.tra"), fixture("tiny.lab")}, {}, &report);
  CHECK(report.format == ExplicitFormat::Prism);
  CHECK(m.kind == LabelledModelKind::Mdp);
  const auto& k = *m.kernel;
  CHECK(k.num_states() == 5);
  CHECK(k.num_rows() == 7);
  CHECK(k.num_nonzeros() == 12);
  // State 1, choice 0 (lines "1 0 2 0.5", "1 0 1 0.5"): sorted by column.
  const Index r = k.find_row(1, 0);
  REQUIRE(r >= 0);
  CHECK(k.columns()[static_cast<std::size_t>(k.row_begin(r))] == 1);
  CHECK(k.columns()[static_cast<std::size_t>(k.row_begin(r)) + 1] == 2);
  CHECK(m.action_name(k.find_row(0, 1)) == "b");
  CHECK(m.label_names == std::vector<std::string>{"init", "safe", "target"});
  CHECK(*m.label("safe") == std::vector<StateId>{0, 1, 4});
  CHECK(*m.label("target") == std::vector<StateId>{2});
  CHECK(m.initial_states == std::vector<StateId>{0});
}

TEST_CASE("The tiny model's bounded properties equal the hand values", "[interchange][prism]") {
  // Exact fractions by backward induction by hand (tiny.tra's comment in docs/interchange.md):
  // Pmax [ "safe" U<=9 "target" ] = 1068559/1600000, Pmin [ F<=9 "target" ] = 56953279/1e8 with
  // per-state vector [0.56953279, 0.2, 1, 0.959646393 = 1 - 0.7^9, 0], Pmax [ F<=9 ] =
  // 96922287/1e8.
  auto solve_property = [](const std::string& objective) {
    nlohmann::json spec = {{"model",
                            {{"type", "prism"},
                             {"transitions", fixture("tiny.tra").string()},
                             {"labels", fixture("tiny.lab").string()}}},
                           {"objective", nlohmann::json::parse(objective)}};
    auto p = test::load_json(spec, "tiny-spec");
    return std::make_pair(reach::solve(p), p.built.description);
  };
  auto [ra, d1] = solve_property(
      R"({"type": "reach_avoid", "optimize": "max", "horizon": 9, "target": {"type": "label", "label": "target"}, "safe": {"type": "union", "of": [{"type": "label", "label": "safe"}, {"type": "label", "label": "target"}]}})");
  CHECK(ra.value(0, 0) == Approx(1068559.0 / 1600000).margin(1e-15));
  // Default initial states: those labelled init.
  REQUIRE(d1.initial_states.size() == 1);
  CHECK(d1.initial_states[0].state == 0);
  // The time-dependent strategy at state 0: b,b,b,b,b,a,a,a,b for steps 0..8 (a = choice 0).
  const std::vector<ActionId> expected{1, 1, 1, 1, 1, 0, 0, 0, 1};
  for (Index k = 0; k < 9; ++k)
    CHECK(ra.policy(k, 0) == expected[static_cast<std::size_t>(k)]);
  for (Index k = 0; k < 9; ++k)
    CHECK(ra.policy(k, 1) == 0);  // a at every step
  auto [fmin, d2] = solve_property(
      R"({"type": "reach", "optimize": "min", "horizon": 9, "target": {"type": "label", "label": "target"}})");
  const std::vector<double> vmin{0.56953279, 0.2, 1, 1 - std::pow(0.7, 9), 0};
  for (Index s = 0; s < 5; ++s)
    CHECK(fmin.value(0, s) == Approx(vmin[static_cast<std::size_t>(s)]).margin(1e-15));
  CHECK(vmin[3] == Approx(0.959646393).margin(1e-15));
  auto [fmax, d3] = solve_property(
      R"({"type": "reach", "optimize": "max", "horizon": 9, "target": {"type": "label", "label": "target"}})");
  CHECK(fmax.value(0, 0) == Approx(0.96922287).margin(1e-15));
}

TEST_CASE("Storm's dialect reads into the same model", "[interchange][storm]") {
  const auto dir = test::temp_dir("interchange-storm");
  // Storm: a model type line, no counts, text after p ignored; labels declared by name.
  std::string tra = "mdp\n";
  std::istringstream prism(read(fixture("tiny.tra")));
  std::string line;
  std::getline(prism, line);
  while (std::getline(prism, line))
    tra += line + "\n";
  test::write_file(dir / "tiny.tra", tra);
  test::write_file(dir / "tiny.lab",
                   "#DECLARATION\ninit safe target\n#END\n0 init safe\n1 safe\n2 target\n4 safe\n");
  ExplicitImportReport report;
  auto storm = read_explicit_model({dir / "tiny.tra", dir / "tiny.lab"}, {}, &report);
  auto prism_model = read_explicit_model({fixture("tiny.tra"), fixture("tiny.lab")});
  CHECK(report.format == ExplicitFormat::Storm);
  require_same_kernel(*storm.kernel, *prism_model.kernel);
  CHECK(storm.row_action_name.empty());  // Storm ignores the text after p
  CHECK(*storm.label("safe") == *prism_model.label("safe"));
  CHECK(storm.initial_states == prism_model.initial_states);
  // A forced dialect that does not match is refused at line 1.
  CHECK_THROWS_WITH(read_explicit_model({dir / "tiny.tra", {}, {}, ExplicitFormat::Prism}),
                    Contains("tiny.tra:1:1: expected PRISM's header"));
  fs::remove_all(dir);
}

TEST_CASE("DTMCs read in both dialects; without a .lab state 0 is initial", "[interchange][dtmc]") {
  const auto dir = test::temp_dir("interchange-dtmc");
  test::write_file(dir / "chain.tra", "3 4\n0 1 0.5\n0 0 0.5\n1 2 1\n2 2 1\n");
  test::write_file(dir / "storm.tra", "dtmc\n0 1 0.5\n0 0 0.5\n1 2 1\n2 2 1\n");
  auto a = read_explicit_model({dir / "chain.tra"});
  auto b = read_explicit_model({dir / "storm.tra"});
  CHECK(a.kind == LabelledModelKind::Dtmc);
  CHECK(b.kind == LabelledModelKind::Dtmc);
  require_same_kernel(*a.kernel, *b.kernel);
  CHECK(a.kernel->num_rows() == 3);
  CHECK(a.initial_states == std::vector<StateId>{0});
  fs::remove_all(dir);
}

TEST_CASE("The chunked reader gives the same kernel on one thread and many, any chunk size",
          "[interchange][prism][parallel]") {
  const auto dir = test::temp_dir("interchange-chunks");
  Index rows = 0;
  test::write_file(dir / "m.tra", random_tra(3000, 7, &rows));
  ExplicitImportOptions one;
  one.threads = 1;
  one.chunk_bytes = Index{1} << 30;
  auto reference = read_explicit_model({dir / "m.tra"}, one);
  CHECK(reference.kernel->num_rows() == rows);
  for (Index chunk : {1024, 4096, 100000}) {
    for (int threads : {1, 2, 3}) {
      ExplicitImportOptions o;
      o.threads = threads;
      o.chunk_bytes = chunk;
      INFO("chunk " << chunk << ", threads " << threads);
      auto m = read_explicit_model({dir / "m.tra"}, o);
      require_same_kernel(*m.kernel, *reference.kernel);
      CHECK(m.row_action_name == reference.row_action_name);
      CHECK(m.action_names == reference.action_names);
    }
  }
  // An error deep in the file is reported at the same line whatever the chunking.
  std::string text = read(dir / "m.tra");
  auto at = text.find('\n', text.size() * 2 / 3);
  auto end = text.find('\n', at + 1);
  std::string bad = text.substr(0, at + 1) + "oops\n" + text.substr(end + 1);
  test::write_file(dir / "bad.tra", bad);
  const Index bad_line =
      std::count(text.begin(), text.begin() + static_cast<long>(at) + 1, '\n') + 1;
  for (Index chunk : {1024, 1 << 30}) {
    ExplicitImportOptions o;
    o.threads = 2;
    o.chunk_bytes = chunk;
    CHECK_THROWS_WITH(
        read_explicit_model({dir / "bad.tra"}, o),
        Contains("bad.tra:" + std::to_string(bad_line) + ":1: expected a source state"));
  }
  fs::remove_all(dir);
}

TEST_CASE("Each malformed explicit file is refused with file, line and column",
          "[interchange][errors]") {
  const fs::path dir = test::source_path("tests/interchange/bad");
  Index cases = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".expected") continue;
    std::ifstream in(entry.path());
    std::string expected;
    std::getline(in, expected);
    ExplicitModelFiles files;
    auto with = [&](const char* ext) {
      fs::path p = entry.path();
      p.replace_extension(ext);
      return fs::exists(p) ? p : fs::path();
    };
    files.transitions = with(".tra");
    files.labels = with(".lab");
    files.states = with(".sta");
    INFO(entry.path().filename().string());
    for (int threads : {1, 2}) {
      ExplicitImportOptions o;
      o.threads = threads;
      o.chunk_bytes = 1024;
      try {
        read_explicit_model(files, o);
        FAIL("accepted a malformed file");
      } catch (const FileFormatError& e) {
        CHECK_THAT(e.what(), Contains(expected));
        CHECK_THAT(e.what(), Catch::Matchers::StartsWith(dir.string()));
        CHECK(e.line() >= 1);
      }
    }
    ++cases;
  }
  CHECK(cases >= 35);
}

TEST_CASE("Files with a choice summing to 1 within the tolerance, normalized on request",
          "[interchange][prism]") {
  const auto dir = test::temp_dir("interchange-normalize");
  test::write_file(dir / "six.tra",
                   "2 2 4\n0 0 0 0.3333333\n0 0 1 0.6666666\n1 0 1 0.5\n1 0 0 0.5\n");
  auto kept = read_explicit_model({dir / "six.tra"});
  CHECK(kept.kernel->row_sum(0) == Approx(0.9999999).margin(1e-15));
  CHECK(kept.kernel->deficit().rows_with_deficit == 1);  // kept as the mass of leaving
  ExplicitImportOptions o;
  o.normalize = true;
  ExplicitImportReport report;
  auto normalized = read_explicit_model({dir / "six.tra"}, o, &report);
  CHECK(normalized.kernel->row_sum(0) == Approx(1).margin(1e-15));
  CHECK(report.largest_sum_deviation == Approx(1e-7).margin(1e-12));
  o.normalize = false;
  o.sum_tolerance = 1e-9;
  CHECK_THROWS_WITH(read_explicit_model({dir / "six.tra"}, o),
                    Contains("six.tra:2: the probabilities of state 0, choice 0 (lines 2-3) sum to "
                             "0.9999998999999999, expected 1 (within 1e-09"));
  fs::remove_all(dir);
}

TEST_CASE("Written files read back to the same model, bit for bit", "[interchange][prism]") {
  const auto dir = test::temp_dir("interchange-write");
  test::write_file(dir / "m.tra", random_tra(500, 11));
  auto m = read_explicit_model({dir / "m.tra"});
  // Values that need all 17 digits survive too.
  for (auto fmt : {ExplicitFormat::Prism, ExplicitFormat::Storm}) {
    auto files =
        write_explicit_model(m, dir / (fmt == ExplicitFormat::Prism ? "p" : "s"), fmt, true);
    REQUIRE(files.size() == 3);
    auto back = read_explicit_model({files[0], files[1], files[2]});
    require_same_kernel(*back.kernel, *m.kernel);
    CHECK(back.initial_states == m.initial_states);
    if (fmt == ExplicitFormat::Prism)
      CHECK(back.row_action_name.size() == m.row_action_name.size());
    CHECK(back.valuations.size() == 500);
  }
  // No partial files are left when writing fails (a directory where the .lab should go).
  fs::create_directories(dir / "blocked.lab");
  CHECK_THROWS_AS(write_explicit_model(m, dir / "blocked"), IoError);
  CHECK(!fs::exists(dir / "blocked.tra"));
  CHECK(!fs::exists(dir / "blocked.tra.part"));
  fs::remove_all(dir);
}

TEST_CASE("The interchange examples give their values by hand and closed form",
          "[interchange][examples]") {
  auto v0 = [](const char* name) {
    auto loaded = test::load_file(test::source_path(std::string("examples/interchange/") + name));
    auto r = reach::solve(loaded);
    std::vector<Real> out;
    for (const auto& s : loaded.built.description.initial_states)
      out.push_back(r.value(0, s.state));
    return std::make_pair(out, r);
  };
  // 1068559/1600000 by hand (exact fractions), as in the bounded-property test above.
  CHECK(v0("tiny_prism.json").first.at(0) == Approx(1068559.0 / 1600000).margin(1e-15));
  // Pmin [ "safe" U "target" ] = 0.5 * 0.2 (state 0 plays a, state 1 plays b).
  auto [tiny, r] = v0("tiny_unbounded.json");
  CHECK(tiny.at(0) == Approx(0.1).margin(1e-15));
  CHECK(r.policy(0, 0) == 0u);
  CHECK(r.policy(0, 1) == 1u);
  // Gambler's ruin, bold (0.55) everywhere: (1 - r^i) / (1 - r^10), r = 0.45 / 0.55.
  auto [gambler, g] = v0("gambler_unbounded.json");
  const Real q = 0.45 / 0.55;
  const std::vector<Index> at{1, 5, 9};
  for (std::size_t i = 0; i < at.size(); ++i)
    CHECK(gambler.at(i) == Approx((1 - std::pow(q, at[i])) / (1 - std::pow(q, 10))).margin(1e-10));
  CHECK(g.unbounded.precision <= 1e-10);
}

// --- issue 30: PRISM users' files load as PRISM loads them --------------------------------

TEST_CASE("A PRISM header whose counts the file cannot hold is refused at line 1",
          "[interchange][prism][errors]") {
  const auto dir = test::temp_dir("interchange-header-size");
  // One line "0 0 0 1\n" is 8 bytes: the file has room for (8 + 1) / 8 = 1 transition (the last
  // line may lack its newline), so 10^9 are refused before anything is allocated from them.
  test::write_file(dir / "huge.tra", "1000000000 1000000000 1000000000\n0 0 0 1\n");
  CHECK_THROWS_WITH(read_explicit_model({dir / "huge.tra"}),
                    Contains("huge.tra:1:23: the header declares 1000000000 transitions, but the "
                             "8 bytes after it hold at most 1"));
  // 10^9 states and one choice: refused at the end of the body, with no more than the file's
  // one choice allocated for the states (tests/cli/prism_header_limits.sh runs it under ulimit).
  test::write_file(dir / "states.tra", "1000000000 1 1\n0 0 0 1\n");
  CHECK_THROWS_WITH(read_explicit_model({dir / "states.tra"}),
                    Contains("states.tra:2: state 1 has no transitions (the header declares "
                             "1000000000 states"));
  // DTMC lines "0 0 1\n" take 6 bytes: (6 + 1) / 6 = 1.
  test::write_file(dir / "chain.tra", "1000000000 1000000000\n0 0 1\n");
  CHECK_THROWS_WITH(read_explicit_model({dir / "chain.tra"}),
                    Contains("chain.tra:1:12: the header declares 1000000000 transitions, but the "
                             "6 bytes after it hold at most 1"));
  fs::remove_all(dir);
}

TEST_CASE("Three successors at 0.333333 load with PRISM's default tolerance 1e-5",
          "[interchange][prism]") {
  // PRISM refuses a choice when |sum - 1| > 1e-5 (its -sumroundoff default); 3 * 0.333333 =
  // 0.999999 is off by 1e-6 (1.00000000003e-6 in doubles).
  CHECK(ExplicitImportOptions{}.sum_tolerance == 1e-5);
  auto m = read_explicit_model({fixture("thirds.tra"), fixture("thirds.lab")});
  CHECK(m.kernel->row_sum(0) == Approx(0.999999).margin(1e-15));
  ExplicitImportOptions tight;
  tight.sum_tolerance = 1e-6;
  CHECK_THROWS_WITH(read_explicit_model({fixture("thirds.tra")}, tight),
                    Contains("thirds.tra:2: the probabilities of state 0, choice 0 (lines 2-4) sum "
                             "to 0.999999, expected 1 (within 1e-06"));
  // The spec's "sum_tolerance" is the same setting.
  nlohmann::json spec = {{"model",
                          {{"type", "prism"},
                           {"transitions", fixture("thirds.tra").string()},
                           {"labels", fixture("thirds.lab").string()}}},
                         {"objective",
                          {{"type", "reach"},
                           {"optimize", "max"},
                           {"horizon", 1},
                           {"target", {{"type", "label"}, {"label", "safe"}}}}}};
  CHECK_NOTHROW(test::load_json(spec, "thirds-spec"));
  spec["model"]["sum_tolerance"] = 1e-6;
  CHECK_THROWS_WITH(test::load_json(spec, "thirds-spec"), Contains("within 1e-06"));
}

TEST_CASE("normalize divides each choice by its sum before the sum check", "[interchange][prism]") {
  const auto dir = test::temp_dir("interchange-normalize-first");
  // State 0's choice sums to 0.9: outside any tolerance as read, 0.5 + 0.5 once normalised.
  test::write_file(dir / "short.tra", "2 2 3\n0 0 0 0.45\n0 0 1 0.45\n1 0 1 1\n");
  CHECK_THROWS_WITH(read_explicit_model({dir / "short.tra"}), Contains("sum to 0.9, expected 1"));
  ExplicitImportOptions o;
  o.normalize = true;
  ExplicitImportReport report;
  auto m = read_explicit_model({dir / "short.tra"}, o, &report);
  CHECK(m.kernel->row_sum(0) == Approx(1).margin(1e-15));
  CHECK(m.kernel->values()[0] == Approx(0.5).margin(1e-15));
  CHECK(report.largest_sum_deviation == Approx(0.1).margin(1e-15));
  fs::remove_all(dir);
}

TEST_CASE("Deficits within the tolerance: G safe is 0 as read and 1 normalized",
          "[interchange][prism]") {
  // leaky.tra: every choice is 3 x 0.3333333 = 0.9999999, all states safe. Kept as read, the
  // 1e-7 per step leaves for good: the mass staying safe is 0.9999999^k -> 0 (hand). PRISM,
  // which takes each choice to sum to 1, says 1; so does reach with normalize (1/3 each).
  auto solve_g = [](bool normalize) {
    nlohmann::json spec = {{"model",
                            {{"type", "prism"},
                             {"transitions", fixture("leaky.tra").string()},
                             {"labels", fixture("leaky.lab").string()},
                             {"normalize", normalize}}},
                           {"objective",
                            {{"type", "safety"},
                             {"optimize", "max"},
                             {"horizon", "unbounded"},
                             {"safe", {{"type", "label"}, {"label", "safe"}}}}}};
    auto p = test::load_json(spec, "leaky-spec");
    return std::make_pair(reach::solve(p).value(0, 0), p.built.description.model);
  };
  auto [kept, facts] = solve_g(false);
  CHECK(kept == Approx(0).margin(1e-9));
  // The model's report counts the short choices: 1 - 3 * 0.3333333 = 1e-7 each.
  CHECK(facts.at("rows_with_deficit") == 3);
  CHECK(facts.at("max_row_deficit").get<double>() == Approx(1e-7).margin(1e-12));
  auto [normalized, facts_n] = solve_g(true);
  CHECK(normalized == Approx(1).margin(1e-15));
  CHECK(facts_n.at("rows_with_deficit") == 0);
}

TEST_CASE("Files that name some choices' actions and not others load", "[interchange][prism]") {
  // mixed_actions.tra: state 1 is a deadlock with the unnamed self-loop PRISM adds.
  auto m = read_explicit_model({fixture("mixed_actions.tra")});
  const auto& k = *m.kernel;
  CHECK(m.action_name(k.find_row(0, 0)) == "go");
  CHECK(m.action_name(k.find_row(0, 1)) == "stay");
  CHECK(m.action_name(k.find_row(1, 0)).empty());  // unnamed, as in the file
  CHECK(m.action_name(k.find_row(2, 0)) == "stay");
  // Reports label a choice index by its name where every state names it alike, and with the
  // generated "choice k" otherwise (here choice 0 is "go", unnamed and "stay").
  nlohmann::json spec = {
      {"model", {{"type", "prism"}, {"transitions", fixture("mixed_actions.tra").string()}}},
      {"objective",
       {{"type", "reach"},
        {"optimize", "max"},
        {"horizon", 1},
        {"target", {{"type", "nothing"}}}}}};
  auto p = test::load_json(spec, "mixed-spec");
  CHECK(p.built.description.action_labels == std::vector<std::string>{"choice 0", "stay"});
  // Written back, the unnamed choice stays unnamed.
  const auto dir = test::temp_dir("interchange-mixed");
  auto files = write_explicit_model(m, dir / "back");
  CHECK(read(files[0]).find("1 0 1 1\n") != std::string::npos);
  auto back = read_explicit_model({files[0], files[1]});
  for (Index r = 0; r < k.num_rows(); ++r)
    CHECK(back.action_name(r) == m.action_name(r));
  // Many chunks: unnamed choices in every chunk, the same names as read in one piece.
  std::istringstream in(random_tra(3000, 5));
  std::string text, line;
  std::getline(in, line);
  text = line + "\n";
  while (std::getline(in, line)) {
    if (std::stoll(line) % 7 == 0) line = line.substr(0, line.rfind(' '));
    text += line + "\n";
  }
  test::write_file(dir / "many.tra", text);
  ExplicitImportOptions one;
  one.threads = 1;
  one.chunk_bytes = Index{1} << 30;
  auto reference = read_explicit_model({dir / "many.tra"}, one);
  CHECK(reference.action_name(reference.kernel->find_row(7, 0)).empty());
  CHECK(reference.action_name(reference.kernel->find_row(8, 0)) == "act0");
  ExplicitImportOptions o;
  o.threads = 2;
  o.chunk_bytes = 1024;
  auto chunked = read_explicit_model({dir / "many.tra"}, o);
  CHECK(chunked.action_names == reference.action_names);
  CHECK(chunked.row_action_name == reference.row_action_name);
  fs::remove_all(dir);
}

TEST_CASE("A choice summing above 1 within the tolerance is scaled down to 1 and counted",
          "[interchange][prism]") {
  const auto dir = test::temp_dir("interchange-above-one");
  // 3 * 0.333334 = 1.000002: PRISM accepts it (|sum - 1| = 2e-6 <= 1e-5). A probability cannot
  // exceed 1 here, so the choice is divided by its sum (each successor 1/3 by hand) and counted.
  test::write_file(dir / "over.tra",
                   "3 3 5\n0 0 0 0.333334\n0 0 1 0.333334\n0 0 2 0.333334\n1 0 1 1\n2 0 2 1\n");
  ExplicitImportReport report;
  auto m = read_explicit_model({dir / "over.tra"}, {}, &report);
  CHECK(m.kernel->row_sum(0) == Approx(1).margin(1e-15));
  CHECK(m.kernel->values()[0] == Approx(1.0 / 3).margin(1e-15));
  CHECK(report.choices_scaled_down == 1);
  CHECK(report.largest_sum_deviation == Approx(2e-6).margin(1e-12));
  fs::remove_all(dir);
}

TEST_CASE("Model files that are FIFOs or devices are refused before they are read",
          "[interchange][prism][matrix_market]") {
  // Issue 30: a FIFO as the .tra or .lab hung in open(); /dev/zero as a Matrix Market file ran
  // out of memory after 16 s and 2 GB.
  const auto dir = test::temp_dir("interchange-fifo");
  fs::remove_all(dir);
  fs::create_directories(dir);
  REQUIRE(::mkfifo((dir / "f.tra").c_str(), 0600) == 0);
  REQUIRE(::mkfifo((dir / "f.lab").c_str(), 0600) == 0);
  const fs::path tiny = test::source_path("examples/interchange/tiny.tra");
  const fs::path lab = test::source_path("examples/interchange/tiny.lab");
  CHECK_THROWS_MATCHES(read_explicit_model({dir / "f.tra"}), IoError,
                       Catch::Matchers::Message("cannot read " + (dir / "f.tra").string() +
                                                ": it is a FIFO (named pipe), not a regular file"));
  CHECK_THROWS_AS(read_explicit_model({tiny, dir / "f.lab"}), IoError);
  CHECK_THROWS_AS(read_explicit_model({tiny, lab, dir / "f.lab"}), IoError);  // as the .sta
  CHECK_THROWS_WITH(read_matrix_market_model("/dev/zero", "/dev/zero", {}),
                    Contains("/dev/zero: it is a character device"));
  auto m = read_explicit_model({tiny, lab});
  write_matrix_market(*m.kernel, dir / "k.mtx", dir / "k.groups.mtx");
  CHECK_THROWS_WITH(read_matrix_market_model(dir / "k.mtx", "/dev/urandom", {}),
                    Contains("/dev/urandom: it is a character device"));
  CHECK_THROWS_AS(read_matrix_market_model(dir / "f.tra", dir / "k.groups.mtx", {}), IoError);
  CHECK_THROWS_AS(read_matrix_market_model(dir / "k.mtx", dir / "k.groups.mtx", dir / "f.lab"),
                  IoError);
  fs::remove_all(dir);
}

TEST_CASE("A .tra whose first line is blank says so at line 1", "[interchange][prism]") {
  // Issue 30: it said "the file is empty".
  const auto dir = test::temp_dir("interchange-blank");
  fs::create_directories(dir);
  test::write_file(dir / "blank.tra",
                   "\n" + read(test::source_path("examples/interchange/tiny.tra")));
  CHECK_THROWS_WITH(read_explicit_model({dir / "blank.tra"}),
                    Contains("blank.tra:1: the first line is blank"));
  fs::remove_all(dir);
}
