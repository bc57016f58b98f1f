// SPDX-License-Identifier: Apache-2.0
// reach export: PRISM/Storm explicit files with the property, or Matrix Market.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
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
  if (format == "matrix_market") {
    const std::string matrix = prefix + ".mtx", group_file = prefix + ".groups.mtx";
    // Matrix Market stores the matrix itself: multiplied out (after the memory check) where the
    // kernel does not store one, and said so.
    const auto explicit_kernel = kernel.materialize();
    if (b.problem->explicit_kernel() == nullptr)
      std::printf("the %s kernel was multiplied out: %lld nonzeros\n", kernel.storage().c_str(),
                  static_cast<long long>(explicit_kernel->num_nonzeros()));
    reach::write_matrix_market(*explicit_kernel, matrix, group_file);
    std::printf("wrote %s and %s: %lld states, %lld choices, %lld transitions\n", matrix.c_str(),
                group_file.c_str(), static_cast<long long>(explicit_kernel->num_states()),
                static_cast<long long>(explicit_kernel->num_rows()),
                static_cast<long long>(explicit_kernel->num_nonzeros()));
    return kOk;
  }
  reach::PrismEncoding enc = reach::PrismEncoding::Auto;
  for (const auto& [name, value] : reach::kPrismEncodingNames)
    if (name == encoding) enc = value;
  std::vector<std::filesystem::path> written;
  const auto e = reach::export_prism(
      *b.problem, b.description.action_labels, initial, prefix, enc,
      format == "storm" ? reach::ExplicitFormat::Storm : reach::ExplicitFormat::Prism, &written);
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
  if (format == "storm")
    std::printf("storm --explicit %s.tra %s.lab --prop '%s'\n", prefix.c_str(), prefix.c_str(),
                e.property.c_str());
  else
    std::printf(
        "prism -importtrans %s.tra -importlabels %s.lab -importstates %s.sta -mdp "
        "-explicit %s.props\n",
        prefix.c_str(), prefix.c_str(), prefix.c_str(), prefix.c_str());
  return kOk;
}

}  // namespace reach::cli
