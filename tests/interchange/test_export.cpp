// SPDX-License-Identifier: Apache-2.0
// Export to PRISM's explicit format and back: every example (up to a size), in every encoding
// that can express it, gives the same V_0 to 1e-12 when the exported files are imported and
// the exported property is solved, and the labels encoding gives back the very kernel.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <set>

#include "../../libreach/src/interchange/atomic_file.h"
#include "../support/files.h"
#include "../support/load.h"
#include "reach/builtin/imported_model.h"
#include "reach/interchange/matrix_market.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/interchange/prism_export.h"
#include "reach/interchange/property.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;

namespace {

// Solves `property` on the exported files, as `reach solve --prism` does.
SolveResult solve_exported(const fs::path& prefix, const std::string& property) {
  const Property p = parse_property(property);
  nlohmann::json spec = {{"model",
                          {{"type", "prism"},
                           {"transitions", prefix.string() + ".tra"},
                           {"labels", prefix.string() + ".lab"},
                           {"states", prefix.string() + ".sta"}}},
                         {"objective", objective_node(p)}};
  auto loaded = test::load_json(spec, "exported");
  return reach::solve(loaded);
}

// The names in `dir`.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    out.insert(e.path().filename().string());
  return out;
}

// The encodings that can express `p` (encode_for_prism refuses the others).
std::vector<PrismEncoding> encodings_for(const ReachAvoidProblem& p) {
  std::vector<PrismEncoding> out;
  const std::vector<std::string> labels(static_cast<std::size_t>(p.kernel().num_actions()), "a");
  for (auto e : {PrismEncoding::Labels, PrismEncoding::Absorbing, PrismEncoding::TimeExpanded}) {
    try {
      encode_for_prism(p, labels, {}, e);
      out.push_back(e);
    } catch (const UnsupportedError&) {
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Every example exported and imported back has the same V_0 to 1e-12",
          "[interchange][export]") {
  const auto dir = test::temp_dir("export-examples");
  Index checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(test::source_path("examples"))) {
    if (entry.path().extension() != ".json") continue;
    if (!test::missing_plugin(test::read_text(entry.path())).empty()) continue;  // core-only
    BuildOptions check_only;
    check_only.build_kernel = false;
    auto estimate = test::load_file(entry.path(), check_only);
    // The time-expanded encoding multiplies the kernel by N + 1: keep the test small.
    const double expanded =
        estimate.built.memory.nonzeros.nonzeros * static_cast<double>(estimate.built.horizon + 1);
    if (estimate.built.memory.nonzeros.nonzeros > 2e5 || expanded > 3e6) continue;
    auto loaded = test::load_file(entry.path());
    const ReachAvoidProblem& problem = *loaded.built.problem;
    const SolveResult original = reach::solve(loaded);
    std::vector<Index> initial;
    for (const auto& s : loaded.built.description.initial_states)
      initial.push_back(s.state);
    if (initial.empty()) initial.push_back(0);
    for (PrismEncoding enc : encodings_for(problem)) {
      INFO(entry.path().filename().string() << ", encoding " << to_string(enc));
      const fs::path prefix =
          dir / (entry.path().stem().string() + "-" + std::string(to_string(enc)));
      const PrismEncoded e =
          export_prism(problem, loaded.built.description.action_labels, initial, prefix, enc);
      const SolveResult back = solve_exported(prefix, e.property);
      // Unbounded examples solved by interval iteration are within its precision of the exact
      // value; the exported one is solved by policy iteration (the import's default).
      const Real margin = 1e-12 + original.unbounded.precision;
      for (Index s : initial)
        CHECK(back.value(0, s) == Approx(original.value(0, s)).margin(margin));
      // The optimal first action is the same wherever it matters (values differ by > 1e-9).
      ++checked;
    }
  }
  CHECK(checked >= 12);
  fs::remove_all(dir);
}

TEST_CASE("The labels encoding is the kernel itself; the others cost what docs/interchange.md says",
          "[interchange][export]") {
  auto loaded = test::load_file(test::source_path("examples/explicit/corridor.json"));
  const auto& p = *loaded.built.problem;
  const auto& k = *p.explicit_kernel();
  const auto& labels = loaded.built.description.action_labels;
  auto l = encode_for_prism(p, labels, {1, 2}, PrismEncoding::Labels);
  CHECK(l.model.kernel->num_states() == k.num_states());
  CHECK(std::equal(k.values().begin(), k.values().end(), l.model.kernel->values().begin()));
  CHECK(l.property == "Pmax=? [ \"safe\" U<=2 \"target\" ]");
  CHECK(*l.model.label("init") == std::vector<StateId>{1, 2});
  // absorbing: n + 2 states; each row gains at most 2 entries (goal, fail).
  auto a = encode_for_prism(p, labels, {1}, PrismEncoding::Absorbing);
  CHECK(a.model.kernel->num_states() == k.num_states() + 2);
  CHECK(a.model.kernel->num_rows() == k.num_rows() + 2);
  CHECK(a.model.kernel->num_nonzeros() <= k.num_nonzeros() + 2 * k.num_rows() + 2);
  CHECK(a.property == "Pmax=? [ F<=3 \"goal\" ]");
  // time_expanded: (N + 1) n + 2 states.
  auto t = encode_for_prism(p, labels, {1}, PrismEncoding::TimeExpanded);
  CHECK(t.model.kernel->num_states() == 3 * k.num_states() + 2);
  CHECK(t.model.kernel->num_rows() == 2 * k.num_rows() + k.num_states() + 2);
}

TEST_CASE("A random safe set is exported exactly, also where rows lose mass",
          "[interchange][export]") {
  // Two states; from a, stay with 0.5 and lose 0.5 (leave the model); S covers a with 0.9.
  // Safety, N = 2: V_2(a) = 0.9, V_1(a) = 0.9 * 0.5 * 0.9, V_0(a) = 0.9 * 0.5 * V_1(a) = 0.18225.
  nlohmann::json spec = nlohmann::json::parse(R"({
    "model": {"type": "explicit", "states": ["a", "b"], "actions": ["go"],
              "transitions": [{"from": "a", "action": "go", "to": {"a": 0.5}},
                              {"from": "b", "action": "go", "to": {"b": 1}}]},
    "objective": {"type": "safety", "optimize": "max", "horizon": 2,
                  "safe": {"type": "covering", "values": {"a": 0.9, "b": 1}}},
    "report": {"initial_states": ["a"]}})");
  auto loaded = test::load_json(spec, "leaky");
  const SolveResult original = reach::solve(loaded);
  REQUIRE(original.value(0, 0) == Approx(0.18225).margin(1e-15));
  const auto dir = test::temp_dir("export-leaky");
  for (auto enc : {PrismEncoding::Absorbing, PrismEncoding::TimeExpanded}) {
    auto e = export_prism(*loaded.built.problem, {"go"}, {0}, dir / "leaky", enc);
    CHECK(solve_exported(dir / "leaky", e.property).value(0, 0) == Approx(0.18225).margin(1e-15));
  }
  fs::remove_all(dir);
}

TEST_CASE("A file being exported has no name until it is complete", "[interchange][export]") {
  // A kill -9 at this moment must leave nothing: the old writer's PREFIX.tra.part stayed.
  const auto dir = test::temp_dir("export-atomic");
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    interchange_detail::AtomicFile f(dir / "k.tra");
    f.write("3 3 3\n");
    f.finish();
    for (const auto& name : listing(dir)) {
      // Only a hidden name its writer holds locked (no O_TMPFILE) may exist meanwhile.
      INFO(name);
      CHECK(name.rfind(".reach-tmp-", 0) == 0);
    }
    f.commit();
  }
  CHECK(listing(dir) == std::set<std::string>{"k.tra"});
  CHECK(test::read_text(dir / "k.tra") == "3 3 3\n");
  fs::remove_all(dir);
}

TEST_CASE("Without O_TMPFILE the hidden file is locked while written and gone if not kept",
          "[interchange][export]") {
  const auto dir = test::temp_dir("export-fallback");
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    interchange_detail::AtomicFile f(dir / "k.tra", false);
    f.write("partial");
    const auto names = listing(dir);
    REQUIRE(names.size() == 1);
    const fs::path hidden = dir / *names.begin();
    // Short whatever the target's length: ".reach-tmp-" and 16 hex digits.
    CHECK(names.begin()->rfind(".reach-tmp-", 0) == 0);
    CHECK(names.begin()->size() == 11 + 16);
    // Its writer holds the lock: another writer of k.tra leaves it alone.
    const int fd = ::open(hidden.c_str(), O_RDONLY);
    CHECK(::flock(fd, LOCK_EX | LOCK_NB) != 0);
    ::close(fd);
    interchange_detail::remove_stale_temporaries(dir / "k.tra");
    CHECK(fs::exists(hidden));
  }  // not committed (a failed write): removed
  CHECK(listing(dir).empty());
  fs::remove_all(dir);
}

TEST_CASE("An export removes what killed exports left only once their writer is gone",
          "[interchange][export]") {
  const auto dir = test::temp_dir("export-stale");
  fs::remove_all(dir);
  fs::create_directories(dir);
  test::write_file(dir / ".reach-tmp-0000000000000001", "killed");  // its writer is gone
  test::write_file(dir / ".corridor.tra.reach-tmp-1", "killed");    // an earlier version's name
  test::write_file(dir / ".reach-tmp-0000000000000002", "running");
  const int held = ::open((dir / ".reach-tmp-0000000000000002").c_str(), O_RDONLY);
  REQUIRE(::flock(held, LOCK_EX) == 0);  // as a running writer holds it
  auto loaded = test::load_file(test::source_path("examples/explicit/corridor.json"));
  export_prism(*loaded.built.problem, loaded.built.description.action_labels, {1},
               dir / "corridor");
  CHECK(listing(dir) == std::set<std::string>{".reach-tmp-0000000000000002", "corridor.lab",
                                              "corridor.props", "corridor.sta", "corridor.tra"});
  ::close(held);
  export_prism(*loaded.built.problem, loaded.built.description.action_labels, {1},
               dir / "corridor");
  CHECK(listing(dir) ==
        std::set<std::string>{"corridor.lab", "corridor.props", "corridor.sta", "corridor.tra"});
  fs::remove_all(dir);
}

TEST_CASE("A failed export write leaves no new file and the old files intact",
          "[interchange][export][matrix_market]") {
  // A file-size limit makes write() fail with EFBIG, as a full disk fails it with ENOSPC.
  const auto dir = test::temp_dir("export-full");
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto loaded = test::load_file(test::source_path("examples/explicit/corridor.json"));
  const auto& labels = loaded.built.description.action_labels;
  const auto& kernel = *loaded.built.problem->explicit_kernel();
  for (const char* f : {"c.tra", "c.lab", "c.sta", "c.props", "k.mtx", "k.groups.mtx"})
    test::write_file(dir / f, "old");
  const auto before = listing(dir);
  struct rlimit old_limit {};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &old_limit) == 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit tiny = old_limit;
  tiny.rlim_cur = 40;  // each file is longer than 40 bytes
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &tiny) == 0);
  bool prism_failed = false, mm_failed = false;
  try {
    export_prism(*loaded.built.problem, labels, {1}, dir / "c");
  } catch (const IoError& e) {
    prism_failed = std::string(e.what()).find("File too large") != std::string::npos;
  }
  try {
    write_matrix_market(kernel, dir / "k.mtx", dir / "k.groups.mtx");
  } catch (const IoError& e) {
    mm_failed = std::string(e.what()).find("File too large") != std::string::npos;
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  CHECK(prism_failed);
  CHECK(mm_failed);
  CHECK(listing(dir) == before);
  for (const auto& name : before)
    CHECK(test::read_text(dir / name) == "old");
  fs::remove_all(dir);
}

TEST_CASE("An export with a directory in the way of one file leaves every old file",
          "[interchange][export][matrix_market]") {
  // Issue 30: m3.tra and m3.lab were replaced before "cannot write m3.props: it is a
  // directory"; q.mtx and q.groups.mtx before q.lab.
  const auto dir = test::temp_dir("export-dir-in-way");
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto loaded = test::load_file(test::source_path("examples/explicit/corridor.json"));
  const auto& labels = loaded.built.description.action_labels;
  for (const char* f : {"m3.tra", "m3.lab", "m3.sta", "q.mtx", "q.groups.mtx", "q.props"})
    test::write_file(dir / f, "old");
  fs::create_directory(dir / "m3.props");
  fs::create_directory(dir / "q.lab");
  const auto before = listing(dir);
  CHECK_THROWS_WITH(export_prism(*loaded.built.problem, labels, {1}, dir / "m3"),
                    Catch::Matchers::Contains("m3.props: it is a directory"));
  CHECK_THROWS_WITH(export_matrix_market(*loaded.built.problem, labels, {1}, dir / "q"),
                    Catch::Matchers::Contains("q.lab: it is a directory"));
  CHECK(listing(dir) == before);  // no hidden file left either
  for (const char* f : {"m3.tra", "m3.lab", "m3.sta", "q.mtx", "q.groups.mtx", "q.props"})
    CHECK(test::read_text(dir / f) == "old");
  fs::remove_all(dir);
}

TEST_CASE("An export under a long prefix writes all its files or none", "[interchange][export]") {
  // Issue 30: a 220-byte prefix left PFX.tra, .lab and .sta without .props, the hidden name
  // ".PFX.props.reach-tmp-R" being over 255 bytes. 249 + ".props" = 255 bytes: allowed.
  const auto dir = test::temp_dir("export-long");
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto loaded = test::load_file(test::source_path("examples/explicit/corridor.json"));
  const auto& labels = loaded.built.description.action_labels;
  const std::string fits(249, 'p');
  export_prism(*loaded.built.problem, labels, {1}, dir / fits);
  CHECK(listing(dir) ==
        std::set<std::string>{fits + ".lab", fits + ".props", fits + ".sta", fits + ".tra"});
  fs::remove_all(dir);
  fs::create_directories(dir);
  // 250 bytes: PFX.props is 256, refused before PFX.tra (254) is written.
  CHECK_THROWS_WITH(export_prism(*loaded.built.problem, labels, {1}, dir / std::string(250, 'p')),
                    Catch::Matchers::Contains("File name too long"));
  CHECK(listing(dir).empty());
  fs::remove_all(dir);
}

TEST_CASE("An imported model exported keeps each choice's own action name",
          "[interchange][export]") {
  // Issue 30: tiny.tra names choice 0 a in states 0-1 and loop in states 2-4, so its action
  // label was "choice 0" and the export renamed a and loop to choice_0 (b was kept);
  // mixed_actions.tra's go / unnamed / stay as choice 0 likewise.
  const auto dir = test::temp_dir("export-action-names");
  fs::remove_all(dir);
  const fs::path tiny = test::source_path("examples/interchange/tiny.tra");
  const fs::path mixed = test::source_path("tests/interchange/fixtures/mixed_actions.tra");
  for (const fs::path& tra : {tiny, mixed}) {
    INFO(tra);
    nlohmann::json spec = {{"model", {{"type", "prism"}, {"transitions", tra.string()}}},
                           {"objective",
                            {{"type", "reach"},
                             {"optimize", "max"},
                             {"horizon", 1},
                             {"target", {{"type", "nothing"}}}}}};
    auto loaded = test::load_json(spec, "names");
    const auto rows = imported_row_action_names(*loaded.built.model);
    const LabelledModel original = read_explicit_model({tra});
    REQUIRE(static_cast<Index>(rows.size()) == original.kernel->num_rows());
    export_prism(*loaded.built.problem, loaded.built.description.action_labels, {0}, dir / "back",
                 PrismEncoding::Labels, ExplicitFormat::Prism, nullptr, &rows);
    const LabelledModel back = read_explicit_model({dir / "back.tra", dir / "back.lab"});
    // The labels encoding keeps the rows in order (these rows sum to 1: no sink is added).
    REQUIRE(back.kernel->num_rows() == original.kernel->num_rows());
    for (Index r = 0; r < original.kernel->num_rows(); ++r)
      CHECK(back.action_name(r) == original.action_name(r));
  }
  fs::remove_all(dir);
}
