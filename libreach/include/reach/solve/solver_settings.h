// SPDX-License-Identifier: Apache-2.0
// Options of the solvers, and the one list of them (after Drake's Serialize).
//
// SolverSettings::visit hands each setting a spec can give to a visitor, with its name, where
// it is written in a spec ("solver" or "output"), one line of documentation and its range. The
// parameter tables the registry checks specs with and documents (`reach describe`, the JSON
// Schema), the defaults (the member initialisers), reading them from a spec, and the JSON
// conversion all come from that list (settings_parameters, read_settings, to_json,
// from_json), so a setting is written once.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "reach/core/threads.h"
#include "reach/core/types.h"

namespace reach {

class JsonNode;
struct Parameter;

/// Which value functions a result keeps. One vocabulary in specs ("output": {"values": ...}),
/// the CLI (--values), C (REACH_VALUES_*) and Python (store=...).
enum class StoredValues { AllStages, FirstStage };
inline constexpr std::pair<std::string_view, StoredValues> kStoredValuesNames[] = {
    {"all_stages", StoredValues::AllStages}, {"first_stage", StoredValues::FirstStage}};
/// Spellings accepted for compatibility (Python's store="all" / "initial" before 0.3),
/// deprecated: front ends that read them say so.
inline constexpr std::pair<std::string_view, StoredValues> kStoredValuesAliases[] = {
    {"all", StoredValues::AllStages}, {"initial", StoredValues::FirstStage}};
/// The enum of a name or an alias (nullopt if neither); `deprecated` is set for an alias.
std::optional<StoredValues> parse_stored_values(std::string_view name, bool* deprecated = nullptr);
std::string_view to_string(StoredValues v);

/// The interval abstraction of a bounds solve (bounds/interval_bounds.h): product form applied
/// axis by axis without storing rows, or the plain interval MDP with explicit rows (small grids,
/// the reference in tests).
enum class BoundsAbstraction { Product, Plain };
inline constexpr std::pair<std::string_view, BoundsAbstraction> kBoundsAbstractionNames[] = {
    {"product", BoundsAbstraction::Product}, {"plain", BoundsAbstraction::Plain}};
std::string_view to_string(BoundsAbstraction a);

/// The names of an enum setting's values.
inline const auto& enum_names(StoredValues) {
  return kStoredValuesNames;
}
inline const auto& enum_names(BoundsAbstraction) {
  return kBoundsAbstractionNames;
}

/// Where a setting is written in a spec.
enum class SettingPlace { Solver, Output };

/// The range of a numeric setting (inclusive).
struct SettingRange {
  double minimum, maximum;
};

struct SolverSettings {
  /// All stages: V_k for every k (memory (N+1) x n Reals, and each stage's time); first stage:
  /// only V_0 and two work vectors.
  StoredValues stored_values = StoredValues::AllStages;
  /// Keep the policy mu_k(x) (memory N x n action ids).
  bool store_policy = true;
  /// Worker threads for a sweep (0 = all hardware threads). Results do not depend on it.
  int threads = 1;
  /// Unbounded horizons, interval iteration: stop when the bounds are within 2 * precision
  /// (absolute), and report their midpoint.
  Real precision = 1e-6;
  /// Unbounded horizons: the most iterations (policy improvements, or value sweeps).
  Index max_iterations = 1'000'000;
  /// Bounds solves: which interval abstraction.
  BoundsAbstraction abstraction = BoundsAbstraction::Product;
  /// Backward recursion: the reference form of each stage (KernelOperator's optimise, then the
  /// combination) instead of the operator's own, e.g. the fused sweep of an explicit matrix (the
  /// same values bit for bit; for tests and bench/). Not a spec setting.
  bool reference_sweep = false;

  bool store_all_values() const { return stored_values == StoredValues::AllStages; }

  /// Calls visitor(place, name, member, doc, range) for every spec setting (range is null for
  /// settings that are not numbers).
  template <class Visitor>
  void visit(Visitor&& v) {
    v(SettingPlace::Output, "values", stored_values,
      "which value functions the result keeps: all_stages (V_0..V_N) or first_stage (V_0 only)",
      nullptr);
    v(SettingPlace::Output, "policy", store_policy, "keep the policy mu_k(x)", nullptr);
    const SettingRange thread_range{0, kMaxThreads};
    v(SettingPlace::Solver, "threads", threads,
      "worker threads for a sweep (0: all); results do not depend on it", &thread_range);
    const SettingRange precision_range{1e-15, 0.5};
    v(SettingPlace::Solver, "precision", precision,
      "the reported value is within this of the true one (absolute)", &precision_range);
    const SettingRange iteration_range{1, 1e12};
    v(SettingPlace::Solver, "max_iterations", max_iterations,
      "give up (an error) after this many iterations", &iteration_range);
    v(SettingPlace::Solver, "abstraction", abstraction,
      "interval bounds: product (per-axis interval tables, matrix-free) or plain (explicit "
      "interval rows, small grids)",
      nullptr);
  }

  /// The most worker threads any front end accepts (a larger request is refused, not passed
  /// to OpenMP).
  static constexpr int kMaxThreads = kMaxWorkerThreads;
};

/// The parameter table of the settings at `place`, restricted to `names` (all if empty), with
/// the defaults of a default-constructed SolverSettings: what a solver type registers.
std::vector<Parameter> settings_parameters(SettingPlace place,
                                           std::vector<std::string_view> names = {});
/// Reads the settings at `place` that `node` has (already checked against the table above).
void read_settings(const JsonNode& node, SettingPlace place, SolverSettings& s);

/// Keys = the settings' names (reference_sweep is not one).
void to_json(nlohmann::json& j, const SolverSettings& s);
/// Reads the keys present; unknown keys throw nlohmann::json::other_error. Missing keys keep
/// their defaults.
void from_json(const nlohmann::json& j, SolverSettings& s);

}  // namespace reach
