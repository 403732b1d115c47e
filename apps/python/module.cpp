// import segue: the compiled part (_segue). segue/__init__.py puts the short names on top and adds
// what is easier in Python (image display in notebooks); the GL renderer is its own module
// (_render), imported on first use, so importing segue loads no GL.
#include "common.h"

namespace segue::python {

nlohmann::json to_json(py::handle value, const std::string& what) {
  const py::module_ json = py::module_::import("json");
  std::string text;
  try {
    text = py::str(json.attr("dumps")(value, py::arg("allow_nan") = false)).cast<std::string>();
  } catch (const py::error_already_set& e) {
    raise(what + ": not a JSON value (" + std::string(py::str(e.value())) + ")");
  }
  return nlohmann::json::parse(text);
}

py::object from_json(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

}  // namespace segue::python

PYBIND11_MODULE(_segue, m) {
  namespace py = pybind11;
  using namespace segue::python;
  m.doc() = "segue: read, retarget and synthesize motion capture (the compiled module; use `import segue`)";
  // segue.Error: bad input of any kind (a file, a database, an option). A ValueError, with the
  // file, 1-based line and column (0 when not known) and the message without them.
  static py::exception<Raised> error(m, "Error", PyExc_ValueError);
  error.doc() = "Bad input: a file, a database or an option segue refused. Attributes: message, file, line, column (0: not known).";
  error.attr("__module__") = "segue";
  register_error_translator(error);
  bind_motion(m);
  bind_database(m);
  bind_synth(m);
}
