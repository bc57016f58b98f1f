// SPDX-License-Identifier: Apache-2.0
// The write stage: a solved problem -> a result directory, atomically (AtomicDirectory):
//   summary.json   the problem's description, V_0 at the initial states, diagnostics, and the
//                  provenance record (spec file and its SHA-256, version, settings, times)
//   values.npy     float64, shape (N+1, #states) (or (1, #states) if only V_0 was kept):
//                  row k is V_k
//   policy.npy     uint32, shape (N, #states): row k is mu_k, entries are action ids
//                  (labels in summary.json "actions")
// It reads the problem, the result and the provenance only, never the spec.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reach/core/version.h"
#include "reach/problem/reach_avoid_problem.h"
#include "reach/result/problem_description.h"
#include "reach/result/solve_result.h"
#include "reach/solve/solver_settings.h"

namespace reach {

/// Where a result came from.
struct Provenance {
  std::string spec_file;
  std::string spec_sha256;
  std::string reach_version;
  nlohmann::json plugins = nlohmann::json::array();  ///< [{name, version, path}]
  SolverSettings settings;
  double read_seconds = 0;
  double model_seconds = 0;  ///< model, sections and sets
  double kernel_seconds = 0;
  double covering_seconds = 0;
};

/// `s` with every byte that is not part of valid UTF-8 written as \xNN (JSON text is UTF-8;
/// file names and labels are bytes). Valid UTF-8 is kept as it is.
std::string json_safe_string(const std::string& s);

/// Peak resident memory of this process so far, in MiB.
double peak_memory_mib();

/// The summary.json document (also printed by the CLI). Strings that are not UTF-8 are escaped
/// (json_safe_string) and listed under "escaped_strings".
nlohmann::json make_summary(const ReachAvoidProblem& problem, const ProblemDescription& description,
                            const SolveResult& result, const Provenance& provenance);

/// Writes summary.json, values.npy and policy.npy into `directory` atomically.
void write_result(const std::filesystem::path& directory, const ReachAvoidProblem& problem,
                  const ProblemDescription& description, const SolveResult& result,
                  const Provenance& provenance);

/// The same files with a summary made before (e.g. kept with a pickled result).
void write_result(const std::filesystem::path& directory, const SolveResult& result,
                  const nlohmann::json& summary);

}  // namespace reach
