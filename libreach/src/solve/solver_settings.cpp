#include "reach/solve/solver_settings.h"

#include <nlohmann/json.hpp>

namespace reach {

void to_json(nlohmann::json& j, const SolverSettings& s) {
  j = nlohmann::json{{"store_all_values", s.store_all_values},
                     {"store_policy", s.store_policy},
                     {"threads", s.threads},
                     {"precision", s.precision},
                     {"max_iterations", s.max_iterations}};
}

void from_json(const nlohmann::json& j, SolverSettings& s) {
  for (const auto& [key, value] : j.items()) {
    if (key == "store_all_values")
      s.store_all_values = value.get<bool>();
    else if (key == "store_policy")
      s.store_policy = value.get<bool>();
    else if (key == "threads")
      s.threads = value.get<int>();
    else if (key == "precision")
      s.precision = value.get<Real>();
    else if (key == "max_iterations")
      s.max_iterations = value.get<Index>();
    else
      throw nlohmann::json::other_error::create(
          501,
          "unknown solver setting '" + key +
              "' (known: store_all_values, store_policy, threads, precision, max_iterations)",
          &j);
  }
}

}  // namespace reach
