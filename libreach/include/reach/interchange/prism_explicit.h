// SPDX-License-Identifier: Apache-2.0
// PRISM's and Storm's explicit model files (.tra, .lab, .sta): reading and writing
// (docs/interchange.md gives the formats).
//
//   PRISM .tra   "n c m" (MDP) or "n m" (DTMC), then "i k j p [action]" or "i j p [action]"
//   Storm .tra   "mdp" or "dtmc", then the same lines without a header (text after p ignored)
//   PRISM .lab   0="init" 1="safe" ...   then   "state: labelIndex labelIndex ..."
//   Storm .lab   #DECLARATION / names / #END   then   "state name name ..."
//   .sta         "(x,y)"   then   "state:(1,2)"
//
// Reading is built for 10^6-10^8-state models: the .tra is read in chunks (a small buffer per
// thread, never the whole file), each chunk cut at a choice boundary, counted in a first pass
// and parsed (std::from_chars) into the final CSR arrays in a second, so the memory is the
// kernel's plus one chunk per thread. Every bad file is a FileFormatError naming file, line and
// column: a choice not summing to 1, unsorted or repeated lines, a state with no choices, a
// label never declared, no "init" label, header counts that the body contradicts.
#pragma once

#include <filesystem>

#include "reach/interchange/labelled_model.h"

namespace reach {

enum class ExplicitFormat { Auto, Prism, Storm };
inline constexpr std::pair<std::string_view, ExplicitFormat> kExplicitFormatNames[] = {
    {"auto", ExplicitFormat::Auto},
    {"prism", ExplicitFormat::Prism},
    {"storm", ExplicitFormat::Storm}};

struct ExplicitModelFiles {
  std::filesystem::path transitions;             ///< .tra (required)
  std::filesystem::path labels;                  ///< .lab (empty: no labels, state 0 initial)
  std::filesystem::path states;                  ///< .sta (optional)
  ExplicitFormat format = ExplicitFormat::Auto;  ///< Auto: told apart by the first line
};

struct ExplicitImportOptions {
  /// A choice must have |sum - 1| <= this (PRISM's check and its default, -sumroundoff 1e-5);
  /// a shortfall is kept (the probability of leaving the model, counted as failure) unless
  /// `normalize`.
  Real sum_tolerance = 1e-5;
  /// Divide each choice by its sum before the tolerance check (so any sum is accepted); the
  /// largest change is reported.
  bool normalize = false;
  /// Worker threads (0: all hardware threads).
  int threads = 0;
  /// Bytes of text per chunk (a chunk grows to the end of the choice it cuts).
  Index chunk_bytes = Index{8} << 20;
};

struct ExplicitImportReport {
  ExplicitFormat format = ExplicitFormat::Prism;
  Index bytes = 0;                 ///< size of the .tra
  double seconds = 0;              ///< wall time of the whole import
  Real largest_sum_deviation = 0;  ///< max over choices of |sum - 1| as read
  /// Choices that summed above 1 (within the tolerance) and were divided by their sum.
  Index choices_scaled_down = 0;
  int threads = 1;
};

LabelledModel read_explicit_model(const ExplicitModelFiles& files,
                                  const ExplicitImportOptions& options = {},
                                  ExplicitImportReport* report = nullptr);

/// Reads a .lab (either dialect) for `model` and sets its labels and initial states.
void read_explicit_labels(const std::filesystem::path& labels, LabelledModel& model,
                          ExplicitFormat format = ExplicitFormat::Auto);

/// Writes `model` as PREFIX.tra, PREFIX.lab (always, with "init") and PREFIX.sta (if the
/// model has valuations, or `write_states`), in PRISM's or Storm's dialect. Probabilities are
/// written in the shortest form that reads back to the same double. Files appear whole or not
/// at all (written to temporary names, then renamed). Returns the paths written.
std::vector<std::filesystem::path> write_explicit_model(
    const LabelledModel& model, const std::filesystem::path& prefix,
    ExplicitFormat format = ExplicitFormat::Prism, bool write_states = false);

}  // namespace reach
