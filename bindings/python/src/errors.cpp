// SPDX-License-Identifier: Apache-2.0
// reach.Error and its subclasses: one per error code of libreach (core/error.h), with the
// messages of the reach command.
#include "bindings.h"

namespace reach::python {

void def_errors(py::module_& m) {
  static py::exception<reach::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<reach::SpecError> spec_error(m, "SpecError", error.ptr());
  static py::exception<reach::ModelError> model_error(m, "ModelError", error.ptr());
  static py::exception<reach::UnsupportedError> unsupported_error(m, "UnsupportedError",
                                                                  error.ptr());
  static py::exception<reach::IoError> io_error(m, "IoError", error.ptr());
  static py::exception<reach::PluginError> plugin_error(m, "PluginError", error.ptr());
  static py::exception<reach::ExternalError> external_error(m, "ExternalError", error.ptr());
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
  external_error.doc() =
      "A system outside libreach failed (a plugin's device or service; "
      "reach.surveillance.DeviceError for cameras).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const reach::SpecError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(spec_error.ptr())(e.what());
      exc.attr("file") = e.file();
      exc.attr("pointer") = e.json_pointer();
      exc.attr("detail") = e.detail();
      PyErr_SetObject(spec_error.ptr(), exc.ptr());
    } catch (const SolveCancelled& e) {
      PyErr_SetString(cancelled.ptr(), e.what());
    } catch (const reach::Error& e) {
      // The exception class of the error's code (one table: core/error.h).
      PyObject* type = error.ptr();
      switch (e.code()) {
        case ErrorCode::Model:
          type = model_error.ptr();
          break;
        case ErrorCode::Unsupported:
          type = unsupported_error.ptr();
          break;
        case ErrorCode::Io:
          type = io_error.ptr();
          break;
        case ErrorCode::Plugin:
          type = plugin_error.ptr();
          break;
        case ErrorCode::External:
          type = external_error.ptr();
          break;
        case ErrorCode::Cancelled:
          type = cancelled.ptr();
          break;
        case ErrorCode::InvalidArgument:
          type = PyExc_ValueError;
          break;
        case ErrorCode::Spec: {  // a SpecError without file and pointer (an expression)
          py::object exc = py::reinterpret_borrow<py::object>(spec_error.ptr())(e.what());
          exc.attr("file") = "";
          exc.attr("pointer") = "";
          exc.attr("detail") = e.what();
          PyErr_SetObject(spec_error.ptr(), exc.ptr());
          return;
        }
        case ErrorCode::OutOfMemory:  // what Python users catch for memory
          type = PyExc_MemoryError;
          break;
        case ErrorCode::Internal:
          break;
      }
      PyErr_SetString(type, e.what());
    }
  });
}

}  // namespace reach::python
