// SPDX-License-Identifier: Apache-2.0
#include "reach/output/result_writer.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "reach/core/error.h"
#include "reach/model/factored_kernel.h"
#include "reach/output/atomic_directory.h"
#include "reach/output/npy.h"
#include "reach/solve/solver_settings.h"

namespace reach {

double peak_memory_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

namespace {

// The "bounds" entry of a bounds solve.
nlohmann::json bounds_summary(const ValueBounds& b, bool unbounded) {
  nlohmann::json j = {
      {"abstraction", b.abstraction},
      {"meaning",
       "V0_lower <= the continuous system's optimal value <= V0_upper, for every point of the "
       "initial state's cell (docs/bounds.md); V0 is the grid value"},
      {"policy", b.certified == "lower"
                     ? "policy.npy is certified: it attains at least V_lower on the continuous "
                       "system"
                     : "policy.npy is certified: it attains at most V_upper on the continuous "
                       "system"},
      {"margins",
       {{"factor_end", b.factor_margin},
        {"largest_row", b.largest_row_margin},
        {"stage", 0x1p-50},
        {"meaning", "outward widening for floating-point rounding"}}},
      {"contraction_order", b.order},
      {"largest_rest_mass", b.largest_rest},
      {"truncation", b.truncation},
      {"table_bytes", b.bytes},
      {"build_seconds", b.build_seconds},
      {"solve_seconds", b.solve_seconds}};
  if (unbounded) j["iteration"] = {{"sweeps", b.iterations}, {"last_change", b.last_change}};
  return j;
}

// The "files" entry: what each array file holds.
nlohmann::json files_summary(const SolveResult& result) {
  using nlohmann::json;
  json files = json::object();
  files["values"] = {{"path", "values.npy"},
                     {"dtype", "float64"},
                     {"shape", {result.value.num_stored_stages(), result.value.num_states()}},
                     {"rows", result.value.all_stages() ? "V_0..V_N" : "V_0 only"}};
  if (!result.policy.data().empty())
    files["policy"] = {{"path", "policy.npy"},
                       {"dtype", "uint32"},
                       {"shape", {result.policy.horizon(), result.policy.num_states()}},
                       {"rows", "mu_0..mu_{N-1}, action ids indexing \"actions\""}};
  if (result.bounds)
    for (const char* side : {"values_lower", "values_upper"}) {
      const ValueFunction& v =
          std::string(side) == "values_lower" ? result.bounds->lower : result.bounds->upper;
      files[side] = {{"path", std::string(side) + ".npy"},
                     {"dtype", "float64"},
                     {"shape", {v.num_stored_stages(), v.num_states()}},
                     {"rows", v.all_stages() ? "V_0..V_N" : "V_0 only"}};
    }
  return files;
}

// Length of the valid UTF-8 sequence (RFC 3629: no overlong forms, surrogates or code points
// above U+10FFFF) at s[i], or 0.
std::size_t utf8_sequence(const std::string& s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size() || byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  return n;
}

std::string pointer_token(const std::string& key) {
  std::string t;
  for (char c : key)
    t += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return t;
}

// Escapes every string (and key) of `j` that is not UTF-8, noting its JSON pointer: paths and
// labels are bytes, and JSON text must be UTF-8 (nlohmann's dump throws otherwise).
void escape_strings(nlohmann::json& j, const std::string& pointer,
                    std::vector<std::string>& fields) {
  if (j.is_string()) {
    auto& s = j.get_ref<std::string&>();
    if (std::string safe = json_safe_string(s); safe != s) {
      s = std::move(safe);
      fields.push_back(pointer);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      escape_strings(j[i], pointer + "/" + std::to_string(i), fields);
  } else if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto& [key, value] : j.items()) {
      const std::string safe = json_safe_string(key);
      if (safe != key) fields.push_back(pointer + "/" + pointer_token(safe) + " (key)");
      escape_strings(value, pointer + "/" + pointer_token(safe), fields);
      out[safe] = std::move(value);
    }
    j = std::move(out);
  }
}

nlohmann::json summary_document(const ReachAvoidProblem& problem,
                                const ProblemDescription& description, const SolveResult& result,
                                const Provenance& provenance) {
  using nlohmann::json;
  json j;
  j["name"] = description.name;
  j["spec_file"] = provenance.spec_file;
  j["objective"] = description.objective;
  j["optimize"] = std::string(to_string(problem.direction()));
  if (problem.unbounded())
    j["horizon"] = "unbounded";
  else
    j["horizon"] = problem.horizon();
  j["status"] = to_string(result.status);
  j["solver"] = result.solver;
  const KernelOperator& kernel = problem.kernel();
  j["model"] = {{"type", description.model_type},
                {"states", kernel.num_states()},
                {"actions", kernel.num_actions()},
                {"rows", kernel.row_groups().num_rows()}};
  if (const TransitionKernel* k = problem.explicit_kernel()) {
    j["model"]["nonzeros"] = k->num_nonzeros();
    j["model"]["kernel_bytes"] = k->memory_bytes();
  } else {
    // Never stored as a matrix: no nonzeros to count.
    j["model"]["nonzeros"] = nullptr;
    j["model"]["kernel_bytes"] = kernel.stored_bytes();
  }
  j["model"]["kernel_storage"] = kernel.storage();
  j["actions"] = description.action_labels;
  if (result.status == SolveStatus::Solved) {
    auto v0 = result.value.stage(0);
    json initial = json::array();
    for (const InitialState& s : description.initial_states) {
      json e = {
          {"state", s.label}, {"index", s.state}, {"V0", v0[static_cast<std::size_t>(s.state)]}};
      if (!s.point.empty()) {
        e["point"] = s.point;
        e["cell_center"] = s.cell_center;
        if (!s.mode_name.empty()) e["mode"] = s.mode_name;
      }
      if (result.bounds) {
        e["V0_lower"] = result.bounds->lower.stage(0)[static_cast<std::size_t>(s.state)];
        e["V0_upper"] = result.bounds->upper.stage(0)[static_cast<std::size_t>(s.state)];
      }
      if (!result.policy.data().empty() && (problem.horizon() > 0 || problem.unbounded())) {
        const ActionId a = result.policy(0, s.state);
        e["action0"] =
            a < description.action_labels.size() ? json(description.action_labels[a]) : json(a);
      }
      initial.push_back(e);
    }
    j["initial_states"] = initial;
    auto [lo, hi] = std::minmax_element(v0.begin(), v0.end());
    j["V0_range"] = {*lo, *hi};
  }
  if (const auto& u = result.unbounded; !u.method.empty())
    j["unbounded"] = {{"method", u.method},
                      {"iterations", u.iterations},
                      {"precision", u.precision},
                      {"precision_meaning", std::string(u.precision_meaning(true))},
                      {"graph_analysis",
                       {{"states_zero", u.states_zero},
                        {"states_one", u.states_one},
                        {"states_left", u.states_maybe},
                        {"end_components", u.end_components},
                        {"seconds", u.graph_seconds}}},
                      {"policy", "stationary: policy.npy has one row"}};
  if (result.bounds) j["bounds"] = bounds_summary(*result.bounds, problem.unbounded());
  if (!description.model.empty()) j["grid"] = description.model;
  for (const auto& [key, value] : description.build.items())
    j[key] = value;
  j["diagnostics"] = {{"max_row_deficit", result.diagnostics.kernel_deficit.max_row_deficit},
                      {"rows_with_deficit", result.diagnostics.kernel_deficit.rows_with_deficit},
                      {"largest_clamp", result.diagnostics.largest_clamp},
                      {"clamped_values", result.diagnostics.clamped_values}};
  j["timings"] = {{"read_seconds", provenance.read_seconds},
                  {"model_seconds", provenance.model_seconds},
                  {"kernel_seconds", provenance.kernel_seconds},
                  {"covering_seconds", provenance.covering_seconds},
                  {"solve_seconds", result.timings.total_seconds},
                  {"stage_seconds", result.timings.stage_seconds}};
  j["peak_memory_mib"] = peak_memory_mib();
  j["provenance"] = {{"spec_file", provenance.spec_file},
                     {"spec_sha256", provenance.spec_sha256},
                     {"reach_version", provenance.reach_version},
                     {"plugins", provenance.plugins},
                     {"settings", provenance.settings}};
  j["files"] = files_summary(result);
  return j;
}

}  // namespace

std::string json_safe_string(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    if (const std::size_t n = utf8_sequence(s, i)) {
      out.append(s, i, n);
      i += n;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(s[i]));
      out += buf;
      ++i;
    }
  }
  return out;
}

nlohmann::json make_summary(const ReachAvoidProblem& problem, const ProblemDescription& description,
                            const SolveResult& result, const Provenance& provenance) {
  nlohmann::json j = summary_document(problem, description, result, provenance);
  std::vector<std::string> fields;
  escape_strings(j, "", fields);
  if (!fields.empty())
    j["escaped_strings"] = {
        {"meaning",
         "these strings (file names, labels) held bytes that are not UTF-8, which JSON cannot "
         "hold: each such byte is written as \\xNN (two hex digits)"},
        {"fields", fields}};
  return j;
}

void write_result(const std::filesystem::path& directory, const ReachAvoidProblem& problem,
                  const ProblemDescription& description, const SolveResult& result,
                  const Provenance& provenance) {
  write_result(directory, result, make_summary(problem, description, result, provenance));
}

void write_result(const std::filesystem::path& directory, const SolveResult& result,
                  const nlohmann::json& summary) {
  AtomicDirectory out(directory);
  write_npy(out.file("values.npy"), result.value.data(),
            {result.value.num_stored_stages(), result.value.num_states()});
  if (!result.policy.data().empty())
    write_npy(out.file("policy.npy"), result.policy.data(),
              {result.policy.horizon(), result.policy.num_states()});
  if (const auto& b = result.bounds) {
    write_npy(out.file("values_lower.npy"), b->lower.data(),
              {b->lower.num_stored_stages(), b->lower.num_states()});
    write_npy(out.file("values_upper.npy"), b->upper.data(),
              {b->upper.num_stored_stages(), b->upper.num_states()});
  }
  {
    std::ofstream file(out.file("summary.json"));
    // make_summary escapes what is not UTF-8; a summary from elsewhere gets U+FFFD rather than
    // an exception after the solve.
    file << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    file.close();
    REACH_THROW_UNLESS(file, IoError, "writing " << out.file("summary.json") << " failed");
  }
  out.commit();
}

}  // namespace reach
