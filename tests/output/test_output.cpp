// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/output/atomic_directory.h"
#include "reach/output/npy.h"
#include "reach/output/result_writer.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;
using Catch::Matchers::Contains;

namespace {
fs::path scratch(const std::string& name) {
  fs::path p =
      fs::temp_directory_path() / ("reach-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

// A result directory as AtomicDirectory writes it.
void commit_result(const fs::path& dest, const std::string& text) {
  AtomicDirectory out(dest);
  std::ofstream(out.file("summary.json")) << text;
  std::ofstream(out.file("values.npy")) << "values";
  out.commit();
}
}  // namespace

TEST_CASE(".npy files round-trip and carry a 64-byte aligned header", "[io][npy]") {
  fs::path dir = scratch("npy");
  fs::create_directories(dir);
  std::vector<double> v{0.5, 1.0, 0.25, 0.0, 1e-300, 1.0};
  write_npy(dir / "a.npy", v, {2, 3});
  auto a = read_npy_double(dir / "a.npy");
  CHECK(a.shape == std::vector<Index>{2, 3});
  CHECK(a.data == v);
  // Header + data: the data starts at a multiple of 64 bytes (format spec, version 1.0).
  CHECK((fs::file_size(dir / "a.npy") - v.size() * 8) % 64 == 0);
  std::vector<double> one{3.0};
  write_npy(dir / "b.npy", one, {1});
  CHECK(read_npy_double(dir / "b.npy").shape == std::vector<Index>{1});
  CHECK_THROWS_WITH(write_npy(dir / "c.npy", one, {2}), Contains("shape holds 2 elements"));
  fs::remove_all(dir);
}

TEST_CASE("AtomicDirectory leaves nothing behind unless committed", "[io][atomic]") {
  fs::path dest = scratch("atomic");
  {
    AtomicDirectory out(dest);
    std::ofstream(out.file("summary.json")) << "{}";
  }  // not committed: as if the run had failed
  CHECK_FALSE(fs::exists(dest));
  for (const auto& e : fs::directory_iterator(dest.parent_path()))
    CHECK(e.path().filename().string().find(dest.filename().string() + ".partial") ==
          std::string::npos);
  {
    AtomicDirectory out(dest);
    std::ofstream(out.file("summary.json")) << "{\"run\": 1}";
    out.commit();
  }
  CHECK(fs::exists(dest / "summary.json"));
  {
    AtomicDirectory out(dest);  // replacing an earlier result is allowed
    std::ofstream(out.file("summary.json")) << "{\"run\": 2}";
    out.commit();
  }
  std::ifstream in(dest / "summary.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text == "{\"run\": 2}");
  fs::remove_all(dest);
  // A folder that is not a result directory is never replaced.
  fs::create_directories(dest);
  std::ofstream(dest / "thesis.tex") << "precious";
  CHECK_THROWS_WITH(AtomicDirectory(dest), Contains("refusing to replace"));
  CHECK(fs::exists(dest / "thesis.tex"));
  fs::remove_all(dest);
}

TEST_CASE("write_result writes summary, values and policy with documented shapes", "[io]") {
  auto spec = test::load_file(fs::path(REACH_SOURCE_DIR) / "examples/explicit/gamble.json");
  auto r = solve(spec);
  fs::path dest = scratch("result");
  write_result(dest, spec, r, test::registry());
  auto values = read_npy_double(dest / "values.npy");
  CHECK(values.shape == std::vector<Index>{3, 3});  // (N + 1, #states)
  CHECK(values.data[0] == Approx(0.95));            // V_0(start)
  CHECK(fs::exists(dest / "policy.npy"));
  std::ifstream in(dest / "summary.json");
  auto summary = nlohmann::json::parse(in);
  CHECK(summary["initial_states"][0]["state"] == "start");
  CHECK(summary["initial_states"][0]["V0"].get<double>() == Approx(0.95));
  CHECK(summary["initial_states"][0]["action0"] == "safe");
  CHECK(summary["files"]["policy"]["shape"] == nlohmann::json::array({2, 3}));
  CHECK(summary["model"]["nonzeros"] == 6);
  fs::remove_all(dest);
}

// Issue 30, item 1: only a marker written by reach that names every entry makes a directory
// replaceable; a summary.json alone (an empty file, a directory, an older reach's) does not.
TEST_CASE("A directory is replaced only when the marker of reach names every entry",
          "[io][atomic]") {
  fs::path dest = scratch("marker");
  write_text(dest / "summary.json", "");
  write_text(dest / "Documents" / "thesis.tex", "precious");
  CHECK_THROWS_WITH(AtomicDirectory(dest), Contains("reach did not write: Documents"));
  CHECK(fs::exists(dest / "Documents" / "thesis.tex"));
  fs::remove_all(dest);
  fs::create_directories(dest / "summary.json");
  write_text(dest / "summary.json" / "keep", "keep");
  CHECK_THROWS_AS(AtomicDirectory(dest), IoError);
  CHECK(fs::exists(dest / "summary.json" / "keep"));
  fs::remove_all(dest);
  // A complete result without the marker (an older reach) is not replaced.
  write_text(dest / "summary.json", "{\"name\": \"old\"}");
  write_text(dest / "values.npy", "values");
  CHECK_THROWS_WITH(AtomicDirectory(dest), Contains("no .reach-result"));
  fs::remove_all(dest);
  // An empty directory is replaced, and what reach wrote is replaced again.
  fs::create_directories(dest);
  commit_result(dest, "{\"run\": 1}");
  CHECK(entries(dest) == std::set<std::string>{".reach-result", "summary.json", "values.npy"});
  commit_result(dest, "{\"run\": 2}");
  CHECK(entries(dest) == std::set<std::string>{".reach-result", "summary.json", "values.npy"});
  // A file the user added, or an entry replaced by a directory, makes it the user's again.
  write_text(dest / "notes.txt", "mine");
  CHECK_THROWS_WITH(AtomicDirectory(dest), Contains("reach did not write: notes.txt"));
  CHECK_THROWS_WITH(check_output_directory(dest), Contains("notes.txt"));
  fs::remove(dest / "notes.txt");
  fs::remove(dest / "values.npy");
  write_text(dest / "values.npy" / "inside", "mine");
  CHECK_THROWS_WITH(AtomicDirectory(dest), Contains("values.npy"));
  CHECK(fs::exists(dest / "values.npy" / "inside"));
  fs::remove_all(dest);
}

TEST_CASE("A spec's output directory must lie inside the base directory", "[io][atomic]") {
  fs::path base = scratch("inside");
  fs::create_directories(base / "sub");
  fs::path outside = scratch("inside-outside");
  fs::create_directories(outside);
  fs::create_directory_symlink(outside, base / "link");
  CHECK(is_inside(base / "out", base));
  CHECK(is_inside(base / "sub" / "deeper" / "x", base));
  CHECK(is_inside(base / "sub" / ".." / "x", base));
  CHECK_FALSE(is_inside(base, base));
  CHECK_FALSE(is_inside(base / "..", base));
  CHECK_FALSE(is_inside(base / ".." / "elsewhere", base));
  CHECK_FALSE(is_inside(outside / "x", base));
  CHECK_FALSE(is_inside(base / "link" / "x", base));  // a symlink out
  CHECK_FALSE(is_inside(base / "link", base));
  fs::remove_all(base);
  fs::remove_all(outside);
}

// Issue 30, item 2: liveness is a lock held for the run's lifetime, not kill(pid, 0), which
// cannot see a run in another PID namespace or on another host.
TEST_CASE("Staging directories of a live run survive another run's cleanup", "[io][atomic]") {
  fs::path parent = scratch("staging");
  fs::create_directories(parent);
  // What a run in another PID namespace left, named for a PID that does not exist here
  // (pid_max is at most 2^22): it is not ours to delete.
  write_text(parent / ".result.partial-4194304-1" / "values.npy", "theirs");
  int to_parent[2], to_child[2];
  REQUIRE(::pipe(to_parent) == 0);
  REQUIRE(::pipe(to_child) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {  // another run writing parent/result
    int code = 1;
    try {
      AtomicDirectory out(parent / "result");
      std::ofstream(out.file("values.npy")) << "values";
      char c = 'r';
      if (::write(to_parent[1], &c, 1) == 1 && ::read(to_child[0], &c, 1) == 1) {
        std::ofstream(out.file("summary.json")) << "{}";
        out.commit();
        code = fs::exists(parent / "result" / "values.npy") ? 0 : 2;
      }
    } catch (...) {
      code = 3;
    }
    ::_exit(code);
  }
  char c = 0;
  REQUIRE(::read(to_parent[0], &c, 1) == 1);
  const std::set<std::string> before = entries(parent);
  CHECK(before.size() >= 2);  // the other namespace's directory and the child's staging
  {
    AtomicDirectory other(parent / "result");  // cleans up abandoned staging directories
    for (const auto& name : before)
      CHECK(fs::exists(parent / name));
  }
  CHECK(::write(to_child[1], &c, 1) == 1);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(fs::exists(parent / ".result.partial-4194304-1" / "values.npy"));
  for (int fd : {to_parent[0], to_parent[1], to_child[0], to_child[1]})
    ::close(fd);
  fs::remove_all(parent);
}

TEST_CASE("The staging directory of a killed run is removed by the next run", "[io][atomic]") {
  fs::path parent = scratch("killed");
  fs::create_directories(parent);
  int to_parent[2];
  REQUIRE(::pipe(to_parent) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    AtomicDirectory out(parent / "result");
    std::ofstream(out.file("values.npy")) << "values";
    char c = 'r';
    if (::write(to_parent[1], &c, 1) == 1) ::pause();
    ::_exit(1);
  }
  char c = 0;
  REQUIRE(::read(to_parent[0], &c, 1) == 1);
  CHECK(entries(parent).size() >= 1);
  ::kill(child, SIGKILL);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  commit_result(parent / "result", "{}");
  CHECK(entries(parent) == std::set<std::string>{"result"});
  ::close(to_parent[0]);
  ::close(to_parent[1]);
  fs::remove_all(parent);
}

// Issue 30, item 3: the staging name does not grow with the destination's (NAME_MAX is 255).
TEST_CASE("A destination name of 240 characters is written and replaced", "[io][atomic]") {
  fs::path parent = scratch("long");
  fs::create_directories(parent);
  const fs::path dest = parent / std::string(240, 'r');
  commit_result(dest, "{\"run\": 1}");
  commit_result(dest, "{\"run\": 2}");
  CHECK(fs::exists(dest / "values.npy"));
  CHECK(entries(parent).size() == 1);
  fs::remove_all(parent);
}

// Issue 30, second round: 256 bytes is one more than NAME_MAX (255) of Linux file systems; it
// escaped as "internal error: filesystem error" and, from a spec, as "not inside".
TEST_CASE("A destination name longer than the file system allows is refused by its length",
          "[io][atomic]") {
  fs::path parent = scratch("toolong");
  fs::create_directories(parent);
  const std::string name(256, 'r');
  CHECK_THROWS_AS(check_output_directory(parent / name), IoError);
  CHECK_THROWS_WITH(check_output_directory(parent / name / "x"),
                    Contains("is 256 bytes long, more than the 255"));
  CHECK_THROWS_AS(AtomicDirectory(parent / name), IoError);
  CHECK_THROWS_AS(check_spec_output_directory(name, "s.json", false), SpecError);
  CHECK_THROWS_WITH(check_spec_output_directory(name, "s.json", true),
                    Contains("is too long") && !Contains("not inside"));
  CHECK(entries(parent).empty());  // no staging directory was left
  commit_result(parent / std::string(255, 'r'), "{}");
  fs::remove_all(parent);
}

// Issue 30, second round: "res/." made the staging directory inside res, which was then
// listed as an entry reach did not write.
TEST_CASE("A destination spelled with a final dot is that directory", "[io][atomic]") {
  fs::path parent = scratch("dot");
  fs::create_directories(parent / "res");
  for (const std::string spelling : {"res/.", "res/./", "res/", "./res/."}) {
    INFO(spelling);
    {
      AtomicDirectory out(parent / spelling);
      CHECK(fs::equivalent(out.destination(), parent / "res"));
      std::ofstream(out.file("values.npy")) << "values";
      out.commit();
    }  // its lock file goes with it
    CHECK(entries(parent / "res") == std::set<std::string>{".reach-result", "values.npy"});
    CHECK(entries(parent) == std::set<std::string>{"res"});
  }
  fs::remove_all(parent);
}

// Issue 30, item 8: a spec file or directory named with bytes that are not UTF-8.
TEST_CASE("Names that are not UTF-8 are escaped in summary.json", "[io]") {
  fs::path dir = scratch("utf8") / "d\xff";
  fs::create_directories(dir);
  const fs::path file = dir / "g\xff.json";
  fs::copy_file(fs::path(REACH_SOURCE_DIR) / "examples/explicit/gamble.json", file);
  auto spec = test::load_file(file);
  auto r = solve(spec);
  const fs::path dest = dir.parent_path() / "out\xff";
  write_result(dest, spec, r, test::registry());
  std::ifstream in(dest / "summary.json");
  auto summary = nlohmann::json::parse(in);  // the parser checks UTF-8
  const std::string recorded = summary["spec_file"];
  CHECK_THAT(recorded, Contains("d\\xff/g\\xff.json"));
  CHECK(summary["provenance"]["spec_file"] == recorded);
  CHECK(summary["escaped_strings"]["fields"] ==
        nlohmann::json::array({"/provenance/spec_file", "/spec_file"}));
  CHECK(summary["initial_states"][0]["V0"].get<double>() == Approx(0.95));  // as above
  CHECK(fs::exists(dest / "values.npy"));
  // Valid UTF-8 (here: é, ✓) is kept as it is.
  CHECK(json_safe_string("caf\xc3\xa9 \xe2\x9c\x93") == "caf\xc3\xa9 \xe2\x9c\x93");
  CHECK(json_safe_string("a\xff\xc3") == "a\\xff\\xc3");
  CHECK(json_safe_string("\xed\xa0\x80") == "\\xed\\xa0\\x80");  // a UTF-16 surrogate
  fs::remove_all(dir.parent_path());
}
