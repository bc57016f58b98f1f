// SPDX-License-Identifier: Apache-2.0
// reach export: PRISM/Storm explicit files with the property, or Matrix Market.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "reach/builtin/imported_model.h"
#include "reach/core/error.h"
#include "reach/interchange/prism_export.h"

namespace reach::cli {

int cmd_export(Host& host, const std::string& file, const ImportRequest& import,
               const std::string& prefix, const std::string& format, const std::string& encoding,
               reach::Index only_initial) {
  auto p = load(host, file, import, build_options(true));
  const auto& b = p.built;
  std::vector<reach::Index> initial;
  for (const auto& s : b.description.initial_states)
    initial.push_back(s.state);
  if (only_initial >= 0) {
    if (only_initial >= b.problem->num_states())
      throw reach::SpecError("--initial-state", "",
                             "state " + std::to_string(only_initial) + " does not exist (" +
                                 std::to_string(b.problem->num_states()) + " states)");
    initial = {only_initial};
  }
  const reach::KernelOperator& kernel = b.problem->kernel();
  const reach::RowGroups groups = kernel.row_groups();
  reach::PrismEncoding enc = reach::PrismEncoding::Auto;
  for (const auto& [name, value] : reach::kPrismEncodingNames)
    if (name == encoding) enc = value;
  std::vector<std::filesystem::path> written;
  // An imported file's own action names, per choice: a choice index may be named a in one state
  // and loop in another, which the action labels ("choice 0") lose (issue 30).
  const std::vector<std::string> row_names = reach::imported_row_action_names(*b.model);
  const std::vector<std::string>* own = row_names.empty() ? nullptr : &row_names;
  // Matrix Market gets the same encoded model as PRISM (with a sink where rows lose mass), so
  // it reads back with its labels and property to the same V_0.
  const auto e =
      format == "matrix_market"
          ? reach::export_matrix_market(*b.problem, b.description.action_labels, initial, prefix,
                                        enc, &written, own)
          : reach::export_prism(
                *b.problem, b.description.action_labels, initial, prefix, enc,
                format == "storm" ? reach::ExplicitFormat::Storm : reach::ExplicitFormat::Prism,
                &written, own);
  const auto& k = *e.model.kernel;
  std::printf("%s encoding: %lld states, %lld choices, %lld transitions (the problem: %lld, %lld",
              std::string(reach::to_string(e.encoding)).c_str(),
              static_cast<long long>(k.num_states()), static_cast<long long>(k.num_rows()),
              static_cast<long long>(k.num_nonzeros()), static_cast<long long>(kernel.num_states()),
              static_cast<long long>(groups.num_rows()));
  if (const reach::TransitionKernel* pk = b.problem->explicit_kernel())
    std::printf(", %lld", static_cast<long long>(pk->num_nonzeros()));
  std::printf(")\n");
  for (const auto& f : written)
    std::printf("wrote %s\n", f.string().c_str());
  std::printf("property: %s\n", e.property.c_str());
  const char* pre = prefix.c_str();
  if (format == "storm")
    std::printf("storm --explicit %s.tra %s.lab --prop '%s'\n", pre, pre, e.property.c_str());
  else if (format == "matrix_market")
    std::printf(
        "reach solve --mm %s.mtx %s.groups.mtx --labels %s.lab --property \"$(cat %s.props)\"\n",
        pre, pre, pre, pre);
  else
    std::printf(
        "prism -importtrans %s.tra -importlabels %s.lab -importstates %s.sta -mdp "
        "-explicit %s.props\n",
        pre, pre, pre, pre);
  return kOk;
}

}  // namespace reach::cli
