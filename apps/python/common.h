#pragma once
// What the binding files of the Python module share: segue::Error raised as segue.Error (with
// file, line and column), JSON across the boundary, and the Clip Python sees (a skeleton with its
// frames). Python never sees a Result: a bad value becomes an exception where it is unwrapped.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/database/database.h"
#include "segue/skeleton/skeleton.h"

namespace segue::python {
namespace py = pybind11;

// Thrown by unwrap/check; module.cpp translates it into segue.Error.
struct Raised {
  Error error;
};
template <typename T>
T unwrap(Result<T>&& r) {
  if (!r) throw Raised{std::move(r.error())};
  return std::move(r).value();
}
inline void check(const Status& s) {
  if (!s) throw Raised{s.error()};
}
// Raised becomes an instance of `error_type` (segue.Error) with message, file, line and column.
// Inline: each extension module registers its own (a Raised thrown in one module's code is
// caught by that module's translator; the type's identity is not shared across modules).
inline void register_error_translator(py::handle error_type) {
  static py::handle type = error_type;
  type.inc_ref();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Raised& r) {
      py::object e = py::reinterpret_borrow<py::object>(type)(r.error.to_string());
      e.attr("message") = r.error.message;
      e.attr("file") = r.error.file;
      e.attr("line") = r.error.line;
      e.attr("column") = r.error.column;
      PyErr_SetObject(type.ptr(), e.ptr());
    }
  });
}
[[noreturn]] inline void raise(std::string message, std::string file = {}) { throw Raised{Error(std::move(message), std::move(file))}; }

// Through JSON text: the same mapping the CLI's --config and --report use, so a dict from Python
// means what the file would. A value JSON cannot hold (NaN, an object) is a segue.Error naming `what`.
nlohmann::json to_json(py::handle value, const std::string& what);
py::object from_json(const nlohmann::json& j);

// A motion as Python holds it: the skeleton and its clip, owned together (arrays handed out are
// views into `clip`, kept alive by the Python object).
struct Motion {
  Skeleton skeleton;
  Clip clip;
  std::string name, format;           // file stem; "bvh", "asf+amc", "fbx", "gltf" or "" when made here
  std::vector<std::string> warnings;  // from reading the file
  std::vector<int> source_rows;       // synthesized: the database row of each frame (else empty)
};
using MotionPtr = std::shared_ptr<Motion>;

// The contents of a segue.Database object (read on first use), or of the database at a path.
std::shared_ptr<const MotionDatabase> database_contents(py::handle db);

void bind_motion(py::module_& m);
void bind_database(py::module_& m);
void bind_synth(py::module_& m);

}  // namespace segue::python
