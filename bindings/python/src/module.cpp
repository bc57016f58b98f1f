// The Python module reach._reach (pybind11); reach/__init__.py re-exports it with the helpers
// written in Python (scipy kernels). Docs: docs/python.md. Stubs: reach/_reach.pyi.
//
// Ownership: a Problem holds the loaded problem by shared_ptr; a Result holds its SolveResult
// the same way, and its NumPy arrays are views whose base is the Result object, so they keep
// the values alive without a copy. Long calls (build, solve, simulate) release the GIL; a solve
// checks for Ctrl-C and for a CancelToken after every stage.
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.h"
#include "reach/sim/continuous_simulation.h"
#include "reach/sim/monte_carlo.h"

using namespace reach::python;
using reach::Index;
using reach::Real;

PYBIND11_MODULE(_reach, m) {
  m.doc() =
      "libreach: stochastic reachability of discrete-time stochastic hybrid systems.\n\n"
      "load(path) reads and builds a JSON spec; Problem.solve() runs the backward recursion and "
      "returns a Result whose values (V_k) and policy (mu_k) are NumPy views. See docs/python.md.";
  m.attr("__version__") = reach::library_version();

  // Exceptions: reach.Error and one subclass per C++ error type, with the same messages.
  static py::exception<reach::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<reach::SpecError> spec_error(m, "SpecError", error.ptr());
  static py::exception<reach::ModelError> model_error(m, "ModelError", error.ptr());
  static py::exception<reach::UnsupportedError> unsupported_error(m, "UnsupportedError",
                                                                  error.ptr());
  static py::exception<reach::IoError> io_error(m, "IoError", error.ptr());
  static py::exception<reach::PluginError> plugin_error(m, "PluginError", error.ptr());
  static py::exception<reach::DeviceError> device_error(m, "DeviceError", error.ptr());
  static py::exception<SolveCancelled> cancelled(m, "Cancelled", error.ptr());
  error.doc() = "Base class of libreach's errors.";
  spec_error.doc() =
      "A malformed spec. Attributes: file, pointer (the JSON pointer), detail (the message "
      "without file and pointer).";
  cancelled.doc() = "A solve stopped by a CancelToken or by its progress callback.";
  model_error.doc() =
      "A model violates a mathematical requirement (a row sums to more than 1, p_K > p_K', a "
      "covering value outside [0, 1]); the message names state and value.";
  unsupported_error.doc() = "A solver or feature cannot handle this problem (the reason is given).";
  io_error.doc() = "A file could not be read or written.";
  plugin_error.doc() = "A plugin could not be found, loaded or registered (file and reason).";
  device_error.doc() = "Camera hardware failed.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const reach::SpecError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(spec_error.ptr())(e.what());
      exc.attr("file") = e.file();
      exc.attr("pointer") = e.json_pointer();
      exc.attr("detail") = e.detail();
      PyErr_SetObject(spec_error.ptr(), exc.ptr());
    } catch (const reach::ModelError& e) {
      PyErr_SetString(model_error.ptr(), e.what());
    } catch (const SolveCancelled& e) {
      PyErr_SetString(cancelled.ptr(), e.what());
    } catch (const reach::UnsupportedError& e) {
      PyErr_SetString(unsupported_error.ptr(), e.what());
    } catch (const reach::IoError& e) {
      PyErr_SetString(io_error.ptr(), e.what());
    } catch (const reach::PluginError& e) {
      PyErr_SetString(plugin_error.ptr(), e.what());
    } catch (const reach::DeviceError& e) {
      PyErr_SetString(device_error.ptr(), e.what());
    } catch (const reach::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<CancelToken>(m, "CancelToken",
                          "A flag another thread sets to stop a solve after its current stage.")
      .def(py::init<>())
      .def("cancel", &CancelToken::cancel, "Asks the solves given this token to stop.")
      .def_property_readonly("cancelled", &CancelToken::cancelled);

  py::class_<Simulation>(m, "Simulation", "Monte Carlo estimate of a policy's success probability.")
      .def_readonly("episodes", &Simulation::episodes)
      .def_readonly("successes", &Simulation::successes)
      .def_readonly("frequency", &Simulation::frequency, "successes / episodes")
      .def_readonly("standard_error", &Simulation::standard_error,
                    "sqrt(frequency (1 - frequency) / episodes)")
      .def("__repr__", [](const Simulation& s) {
        return "Simulation(frequency=" + std::to_string(s.frequency) +
               ", standard_error=" + std::to_string(s.standard_error) +
               ", episodes=" + std::to_string(s.episodes) + ")";
      });

  // Both classes are declared before any method, so that signatures name them in Python terms.
  py::class_<Problem> problem_class(m, "Problem",
                                    "A built reach-avoid problem: from reach.load(path) or "
                                    "reach.Problem.from_arrays(...).");
  py::class_<Result> result_class(m, "Result",
                                  "The values and policy of a solved problem (NumPy views).");
  problem_class
      .def_property_readonly(
          "num_states", [](const Problem& p) { return p.problem ? p.problem->num_states() : 0; })
      .def_property_readonly(
          "num_actions",
          [](const Problem& p) {
            return p.problem ? p.problem->num_actions()
                             : static_cast<Index>(p.loaded->built.model->actions().size());
          })
      .def_property_readonly("horizon",
                             [](const Problem& p) {
                               return p.problem ? p.problem->horizon() : p.loaded->built.horizon;
                             })
      .def_property_readonly("num_nonzeros",
                             [](const Problem& p) {
                               // A factored kernel stores no matrix: 0, without building one
                               // (kernel_storage says so).
                               return p.problem && !p.problem->factored_kernel()
                                          ? p.problem->kernel().num_nonzeros()
                                          : Index{0};
                             })
      .def_property_readonly(
          "kernel_storage",
          [](const Problem& p) {
            return std::string(p.problem && p.problem->factored_kernel() ? "factored" : "sparse");
          })
      .def_property_readonly(
          "name",
          [](const Problem& p) { return p.loaded ? p.loaded->spec.name : std::string("arrays"); })
      .def_property_readonly("objective",
                             [](const Problem& p) {
                               if (p.loaded) return p.loaded->built.description.objective;
                               return std::string(p.problem->objective() == reach::Objective::Safety
                                                      ? "safety"
                                                      : "reach_avoid");
                             })
      .def_property_readonly("direction",
                             [](const Problem& p) {
                               const auto d =
                                   p.problem ? p.problem->direction() : p.loaded->built.direction;
                               return std::string(d == reach::Direction::Sup ? "sup" : "inf");
                             })
      .def_property_readonly(
          "action_labels",
          [](const Problem& p) {
            return p.loaded ? p.loaded->built.description.action_labels
                            : std::vector<std::string>{};
          },
          "The spec's action names, indexed by action id (empty for problems from arrays).")
      .def_property_readonly(
          "initial_states",
          [](const Problem& p) {
            py::list out;
            if (!p.loaded) return out;
            for (const auto& s : p.loaded->built.description.initial_states) {
              py::dict d;
              d["state"] = s.state;
              d["label"] = s.label;
              d["point"] = s.point;
              d["mode"] = s.mode;
              out.append(d);
            }
            return out;
          },
          "The spec's /report/initial_states: state (flat index), label, point, mode.")
      .def_property_readonly(
          "kernel",
          [](py::object self) -> py::object {
            const auto& p = self.cast<const Problem&>();
            if (!p.problem) return py::none();
            const auto& k = p.problem->kernel();
            auto view = [&](auto span) {
              return readonly_view(span.data(), {static_cast<py::ssize_t>(span.size())}, self);
            };
            return py::make_tuple(view(k.row_group_start()), view(k.row_actions()),
                                  view(k.row_start()), view(k.columns()), view(k.values()));
          },
          "The kernel's CSR arrays (row_group_start, row_action, row_start, column, value) as "
          "read-only views (docs/data-layout.md); Problem.from_arrays accepts the tuple.")
      .def(
          "covering",
          [](const Problem& p, const std::string& which) {
            if (!p.problem) throw reach::UnsupportedError("the problem was checked, not built");
            const reach::CoveringSequence* seq = nullptr;
            if (which == "target")
              seq = &p.problem->target();
            else if (which == "safe")
              seq = &p.problem->safe();
            else
              throw py::value_error("covering('" + which + "'): expected 'target' or 'safe'");
            const Index n = p.problem->num_states(), N = p.problem->horizon();
            py::array_t<double> out({N + 1, n});
            auto o = out.mutable_unchecked<2>();
            for (Index k = 0; k <= N; ++k) {
              const auto& f = seq->at(k);
              for (Index x = 0; x < n; ++x)
                o(k, x) = f[x];
            }
            return out;
          },
          py::arg("which"),
          "The covering functions p_k(x) of 'target' (K_k) or 'safe' (K'_k; S_k for safety) as "
          "a new (N+1, n) float64 array.")
      .def_property_readonly("axes", &grid_axes,
                             "Grid models: one dict per axis (name, centers, step, lo, hi), in "
                             "state order; empty for other models.")
      .def_property_readonly(
          "grid_shape", &grid_shape,
          "The shape a value array reshapes to: (modes, n_0, ..., n_{d-1}) for grid models with "
          "several modes, (n_0, ..., n_{d-1}) with one, (num_states,) otherwise (C order).")
      .def_property_readonly(
          "description",
          [](const Problem& p) {
            if (!p.loaded) return py::object(py::dict());
            const auto& d = p.loaded->built.description;
            nlohmann::json j = {{"name", d.name},
                                {"model_type", d.model_type},
                                {"objective", d.objective},
                                {"model", d.model},
                                {"build", d.build}};
            return json_to_python(j);
          },
          "The model's facts as summary.json has them (type, grid axes, build report).")
      .def("solve", &solve, py::arg("threads") = py::none(), py::arg("store") = py::none(),
           py::arg("policy") = py::none(), py::arg("progress") = py::none(),
           py::arg("cancel") = py::none(),
           "Solves the problem by backward recursion (the spec's solver for spec problems).\n\n"
           "threads: worker threads (0 = all; results do not depend on it). store: 'all' keeps "
           "V_0..V_N, 'initial' keeps V_0 only. policy: keep mu_k. progress: called as "
           "progress(stage, horizon) after each stage; return False to cancel. cancel: a "
           "CancelToken. None keeps the spec's setting. The GIL is released while solving; "
           "Ctrl-C raises KeyboardInterrupt, cancelling raises reach.Cancelled.")
      .def("__repr__", [](const Problem& p) {
        return "<reach.Problem '" + (p.loaded ? p.loaded->spec.name : std::string("arrays")) +
               "': " + std::to_string(p.problem ? p.problem->num_states() : 0) + " states>";
      });

  result_class
      .def_property_readonly(
          "values",
          [](py::object self) {
            const auto& r = self.cast<const Result&>();
            const auto& v = r.result->value;
            return readonly_view(v.data().data(), {v.num_stored_stages(), v.num_states()}, self);
          },
          "V as a read-only float64 array of shape (N+1, n) (or (1, n) with store='initial'): row "
          "k is V_k. A view, no copy: it keeps the Result alive.")
      .def_property_readonly(
          "policy",
          [](py::object self) -> py::object {
            const auto& r = self.cast<const Result&>();
            const auto& mu = r.result->policy;
            if (mu.data().empty()) return py::none();
            return readonly_view(mu.data().data(), {mu.horizon(), mu.num_states()}, self);
          },
          "mu as a read-only uint32 array of shape (N, n) (action ids), or None if not stored.")
      .def_property_readonly("horizon", [](const Result& r) { return r.result->value.horizon(); })
      .def_property_readonly("solver", [](const Result& r) { return r.result->solver; })
      .def_property_readonly("solve_seconds",
                             [](const Result& r) { return r.result->timings.total_seconds; })
      .def_property_readonly(
          "diagnostics",
          [](const Result& r) {
            const auto& d = r.result->diagnostics;
            py::dict out;
            out["max_row_deficit"] = d.kernel_deficit.max_row_deficit;
            out["rows_with_deficit"] = d.kernel_deficit.rows_with_deficit;
            out["largest_clamp"] = d.largest_clamp;
            out["clamped_values"] = d.clamped_values;
            return out;
          },
          "max_row_deficit (mass leaving the domain, counted as failure), rows_with_deficit, "
          "largest_clamp, clamped_values.")
      .def(
          "v0",
          [](const Result& r, Index state) {
            auto v = r.result->value.stage(0);
            if (state < 0 || state >= static_cast<Index>(v.size()))
              throw py::index_error("state " + std::to_string(state) + " out of range");
            return v[static_cast<std::size_t>(state)];
          },
          py::arg("state"), "V_0 at a flat state index.")
      .def(
          "summary",
          [](const Result& r) {
            const auto& loaded = r.problem.spec_problem("summary()");
            Host& h = host();
            std::lock_guard lock(h.mutex);
            return json_to_python(reach::make_summary(*loaded.built.problem,
                                                      loaded.built.description, *r.result,
                                                      reach::provenance(loaded, h.registry)));
          },
          "The summary.json document of `reach solve` (spec problems).")
      .def(
          "write",
          [](const Result& r, const std::filesystem::path& directory) {
            const auto& loaded = r.problem.spec_problem("write()");
            Host& h = host();
            std::lock_guard lock(h.mutex);
            reach::write_result(directory, loaded, *r.result, h.registry);
          },
          py::arg("directory"),
          "Writes summary.json, values.npy and policy.npy as `reach solve -o DIR` does.")
      .def(
          "simulate",
          [](const Result& r, Index initial_state, Index episodes, std::uint64_t seed) {
            if (r.result->policy.data().empty() && r.result->value.horizon() > 0)
              throw reach::UnsupportedError("simulation needs the policy: solve with policy=True");
            if (episodes <= 0) throw py::value_error("episodes must be > 0");
            py::gil_scoped_release release;
            auto s = reach::simulate(*r.problem.problem, r.result->policy, initial_state,
                                     {episodes, seed});
            return Simulation{s.episodes, s.successes, s.frequency, s.standard_error};
          },
          py::arg("initial_state"), py::arg("episodes") = 10000, py::arg("seed") = 1,
          "Monte Carlo of the optimal policy on the finite model from a flat state index "
          "(reproducible for a seed, whatever the thread count).")
      .def(
          "simulate_continuous",
          [](const Result& r, std::vector<Real> point, Index mode, Index episodes,
             std::uint64_t seed) {
            const auto& loaded = r.problem.spec_problem("simulate_continuous()");
            const reach::GridModel* g = loaded.built.model->grid_model();
            if (g == nullptr)
              throw reach::UnsupportedError("simulate_continuous needs a grid model");
            if (r.result->policy.data().empty())
              throw reach::UnsupportedError("simulation needs the policy: solve with policy=True");
            if (static_cast<Index>(point.size()) != g->grid.dimension())
              throw py::value_error("point has " + std::to_string(point.size()) +
                                    " coordinates, the grid " +
                                    std::to_string(g->grid.dimension()));
            py::gil_scoped_release release;
            reach::ContinuousSimulationInput in{*g,
                                                *loaded.built.target_set,
                                                *loaded.built.safe_set,
                                                loaded.built.problem->objective(),
                                                loaded.built.horizon,
                                                r.result->policy};
            auto s = reach::simulate_continuous(in, point, mode, {episodes, seed});
            return Simulation{s.episodes, s.successes, s.frequency, s.standard_error};
          },
          py::arg("point"), py::arg("mode") = 0, py::arg("episodes") = 10000, py::arg("seed") = 1,
          "Monte Carlo on the continuous system behind a grid model, from a point (as "
          "`reach simulate` does), applying the grid policy of the cell the state is in.");

  m.def(
      "load",
      [](const std::filesystem::path& path, std::vector<std::string> plugin_path) {
        return load(path, plugin_path, true);
      },
      py::arg("path"), py::arg("plugin_path") = std::vector<std::string>{},
      "Reads and builds the JSON spec at path. Plugins the spec names are looked for in "
      "plugin_path first, then as the reach command does (REACH_PLUGIN_PATH, the installed "
      "plugins). Raises reach.SpecError (with file and pointer), ModelError, PluginError, "
      "IoError.");
  m.def(
      "check",
      [](const std::filesystem::path& path, std::vector<std::string> plugin_path) {
        Problem p = load(path, plugin_path, false);
        const auto& mem = p.loaded->built.memory;
        py::dict d;
        d["states"] = p.loaded->built.model->num_states();
        d["actions"] = static_cast<Index>(p.loaded->built.model->actions().size());
        d["nonzeros"] = mem.nonzeros.nonzeros;
        d["nonzeros_exact"] = mem.nonzeros.exact;
        d["memory_bytes"] = mem.total_bytes();
        return d;
      },
      py::arg("path"), py::arg("plugin_path") = std::vector<std::string>{},
      "Checks a spec as `reach check` does (everything but the kernel is built) and returns its "
      "size: states, actions, nonzeros (estimated unless nonzeros_exact), memory_bytes. Raises "
      "as load() does.");
  m.def("_problem_from_csr", &from_csr, py::arg("num_states"), py::arg("num_actions"),
        py::arg("row_group_start"), py::arg("row_action"), py::arg("row_start"), py::arg("column"),
        py::arg("value"), py::arg("target"), py::arg("safe"), py::arg("horizon"),
        py::arg("objective"), py::arg("direction"));

  def_surveillance(m);
}
