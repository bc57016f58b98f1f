// SPDX-License-Identifier: Apache-2.0
// The extension reach._surveillance (reach/surveillance.py re-exports it): footprints, marginals
// and the scene of a surveillance problem, and the camera's DeviceError. Built with the
// surveillance plugin (REACH_BUILD_SURVEILLANCE); the core module reach._reach does not link it.
// Its functions take the Problem of reach._reach: the section instance the surveillance plugin
// (loaded at run time, as by the reach command) built for the spec is read as its C++ type.
#include <pybind11/stl.h>

#include "bindings.h"
#include "reach/surveillance/camera_geometry.h"
#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/plugin.h"

namespace reach::python {

namespace {

const reach::surveillance::SurveillanceExtension& surveillance_of(const Problem& p) {
  const auto& loaded = p.spec_problem("the surveillance helpers");
  auto it = loaded.built.sections.find("surveillance");
  if (it == loaded.built.sections.end())
    throw reach::UnsupportedError("this problem's spec does not use the surveillance plugin");
  return dynamic_cast<const reach::surveillance::SurveillanceExtension&>(*it->second);
}

py::array footprint_array(const reach::surveillance::Footprint& f) {
  py::array_t<double> a({4, 2});
  for (int i = 0; i < 4; ++i) {
    a.mutable_at(i, 0) = f.vertices[static_cast<std::size_t>(i)].x();
    a.mutable_at(i, 1) = f.vertices[static_cast<std::size_t>(i)].y();
  }
  return a;
}

py::array footprints(const Problem& p, const std::optional<std::vector<Index>>& states) {
  const auto& ext = surveillance_of(p);
  const reach::GridModel& g = *p.grid();
  std::vector<Index> s = states ? *states : std::vector<Index>{};
  if (!states)
    for (Index i = 0; i < g.num_states(); ++i)
      s.push_back(i);
  py::array_t<double> out({static_cast<py::ssize_t>(s.size()), py::ssize_t{4}, py::ssize_t{2}});
  auto o = out.mutable_unchecked<3>();
  std::vector<Real> x(static_cast<std::size_t>(g.grid.dimension()));
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] < 0 || s[i] >= g.num_states())
      throw py::index_error("state " + std::to_string(s[i]) + " is outside 0.." +
                            std::to_string(g.num_states() - 1));
    g.grid.center(g.cell_of_state(s[i]), x);
    const auto f = ext.footprint_at(x.data());
    for (int v = 0; v < 4; ++v) {
      o(static_cast<py::ssize_t>(i), v, 0) = f.vertices[static_cast<std::size_t>(v)].x();
      o(static_cast<py::ssize_t>(i), v, 1) = f.vertices[static_cast<std::size_t>(v)].y();
    }
  }
  return out;
}

py::list marginals(const Problem& p, const std::string& evader) {
  const auto& ext = surveillance_of(p);
  const Index e = ext.evader_index(evader);
  if (e < 0) throw py::key_error("unknown evader '" + evader + "'");
  py::list steps;
  for (const auto& m : ext.marginals(e)) {
    py::dict d;
    d["cells"] = py::array_t<Index>(static_cast<py::ssize_t>(m.cells.size()), m.cells.data());
    d["probability"] =
        py::array_t<double>(static_cast<py::ssize_t>(m.probability.size()), m.probability.data());
    py::array_t<double> centers({static_cast<py::ssize_t>(m.center.size()), py::ssize_t{2}});
    for (std::size_t i = 0; i < m.center.size(); ++i) {
      centers.mutable_at(static_cast<py::ssize_t>(i), 0) = m.center[i].x();
      centers.mutable_at(static_cast<py::ssize_t>(i), 1) = m.center[i].y();
    }
    d["centers"] = centers;
    d["outside"] = m.outside;
    d["mean"] = py::make_tuple(m.mean.x(), m.mean.y());
    steps.append(d);
  }
  return steps;
}

py::dict scene(const Problem& p) {
  const auto& ext = surveillance_of(p);
  const auto& c = ext.config();
  py::dict arena;
  arena["x"] = py::make_tuple(c.arena.x_lo, c.arena.x_hi);
  arena["y"] = py::make_tuple(c.arena.y_lo, c.arena.y_hi);
  arena["cell"] = c.arena.cell;
  py::dict d;
  d["arena"] = arena;
  d["camera_position"] = py::make_tuple(c.camera.position.x(), c.camera.position.y());
  d["camera_height"] = c.camera.height;
  d["evaders"] = c.evader_names;
  py::list starts;
  for (const auto& s : c.evader_starts)
    starts.append(py::make_tuple(s.x, s.y, s.phi));
  d["evader_starts"] = starts;
  d["evader_radius"] = c.evader_model.radius;
  d["samples"] = c.samples;
  d["horizon"] = ext.horizon();
  return d;
}

}  // namespace

}  // namespace reach::python

using namespace reach::python;

PYBIND11_MODULE(_surveillance, s) {
  s.doc() = "Helpers to draw the PTZ surveillance scene (reach.surveillance).";
  // The camera's errors: a subclass of reach.ExternalError (the code of a DeviceError).
  py::module_ core = py::module_::import("reach._reach");
  static py::exception<reach::surveillance::DeviceError> device_error(
      s, "DeviceError", core.attr("ExternalError").ptr());
  device_error.doc() = "Camera hardware failed (a lost connection, a timeout, a refusal).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const reach::surveillance::DeviceError& e) {
      PyErr_SetString(device_error.ptr(), e.what());
    }
  });
  s.def("footprints", &footprints, py::arg("problem"), py::arg("states") = py::none(),
        "Ground footprints of the camera's field of view at the given flat states (all states "
        "if None): an array of shape (m, 4, 2), counter-clockwise quadrilaterals in meters.");
  s.def(
      "footprint",
      [](double pan, double tilt, double zoom) {
        return footprint_array(
            reach::surveillance::footprint(reach::surveillance::CameraGeometry{}, pan, tilt, zoom));
      },
      py::arg("pan"), py::arg("tilt"), py::arg("zoom") = 1.0,
      "The footprint (4, 2) of the paper's camera (Table I) at pan and tilt in radians.");
  s.def("marginals", &marginals, py::arg("problem"), py::arg("evader"),
        "The evader's position distribution for k = 0..N: per step a dict with cells, "
        "probability, centers (m, 2), outside (mass off the arena) and mean.");
  s.def("scene", &scene, py::arg("problem"),
        "Arena bounds, camera position and height, evader names, starts (x, y, heading) and "
        "radius, samples and horizon of a surveillance problem.");
}
