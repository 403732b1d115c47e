// segue.build, segue.open and segue.Database: the motion database file (database/database.h) as
// `segue build`, `add`, `prune`, `tag` and `transitions` use it; options are the keys of
// `segue build --config` (database/options.h), given as keyword arguments.
#include <memory>

#include "common.h"
#include "segue/database/database.h"
#include "segue/database/options.h"
#include "segue/database/tags.h"

namespace segue::python {
namespace {

// The progress callback runs on the building thread with the GIL taken; an exception it raises
// (KeyboardInterrupt, say) is kept and raised when the call returns, and further calls are
// skipped. Between stages the build asks `cancelled`, which also runs Python's signal handlers:
// Ctrl-C (or an exception from the callback) stops the build before it writes, leaving the old
// database (it used to be raised only after the database had been replaced).
struct Progress {
  py::object callback;
  std::shared_ptr<py::error_already_set> raised;
  std::function<void(const char*, long long, long long)> function() {
    return [this](const char* stage, long long done, long long total) {
      py::gil_scoped_acquire locked;
      if (raised) return;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!callback.is_none()) callback(stage, done, total);
      } catch (py::error_already_set& e) {
        raised = std::make_shared<py::error_already_set>(std::move(e));
      }
    };
  }
  std::function<bool()> cancelled() {
    return [this] {
      py::gil_scoped_acquire locked;
      if (!raised && PyErr_CheckSignals() != 0) raised = std::make_shared<py::error_already_set>();
      return raised != nullptr;
    };
  }
  void rethrow() {
    if (raised) throw *raised;
  }
};

py::dict info_dict(const DatabaseInfo& i) { return from_json(info_to_json(i)).cast<py::dict>(); }

// A database as Python holds it: the file, what it says about itself, and its contents read on
// first use (synthesis, rows, clips) and again after every write made through this object.
class Database {
 public:
  explicit Database(std::string path) : path_(std::move(path)) { reread(); }
  const std::string& path() const { return path_; }
  const DatabaseInfo& info() const { return info_; }
  const MotionDatabase& loaded() {
    if (!db_) {
      Result<MotionDatabase> r = Error("");
      {
        py::gil_scoped_release unlocked;
        r = load_database(path_);
      }
      db_ = std::make_shared<MotionDatabase>(unwrap(std::move(r)));
    }
    return *db_;
  }
  std::shared_ptr<const MotionDatabase> shared() {
    loaded();
    return db_;
  }
  void reread(DatabaseInfo after = {}) {
    info_ = unwrap(read_database_info(path_));
    info_.times = after.times;
    info_.work = after.work;
    info_.warnings = after.warnings;
    db_.reset();  // controllers made before keep the contents they were made on
  }
  int clip_index(const std::string& name) const {
    const int c = find_clip(info_.clips, name);
    if (c < 0) throw Raised{unknown_clip(info_.clips, name, path_)};
    return c;
  }

 private:
  std::string path_;
  DatabaseInfo info_;
  std::shared_ptr<MotionDatabase> db_;
};

DatabaseOptions options_from(const py::kwargs& kw) {
  DatabaseOptions o;
  if (kw.size() > 0) check(options_from_json(to_json(kw, "build options"), o, "build options"));
  check(o.validate());
  return o;
}

template <typename T>
py::array_t<T> array_of(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}
}  // namespace

namespace {
using DatabaseClass = py::class_<Database, std::shared_ptr<Database>>;

// What a database holds: clips, rows, transitions, features, tags.
// Long: one Python class's binding chain (each .def a property or method with its docstring).
void bind_database_contents(DatabaseClass& cls) {
  cls.def_property_readonly("path", &Database::path, "The database file's path, as given.")
      .def_property_readonly(
          "info", [](const Database& d) { return info_dict(d.info()); },
          "What the file says (clips, counts of each pruning rule, sigma, parameters) and, after build, add or prune, their times and warnings.")
      .def_property_readonly(
          "clips", [](const Database& d) { return d.info().clips; }, "Clip names, in row order.")
      .def_property_readonly(
          "num_frames", [](const Database& d) { return d.info().frames; }, "Frames of every clip, in all (the rows).")
      .def_property_readonly(
          "num_transitions", [](const Database& d) { return d.info().transitions; }, "Transitions kept after pruning.")
      .def_property_readonly(
          "skeleton", [](Database& d) { return d.loaded().skeleton; }, "The clips' skeleton (a copy).")
      .def(
          "clip",
          [](Database& d, const std::string& name) {
            const int c = d.clip_index(name);
            const MotionDatabase& db = d.loaded();
            auto out = std::make_shared<Motion>();
            out->skeleton = db.skeleton;
            out->clip = db.clips[c];
            out->name = db.info.clips[c];
            const int first = db.info.clip_first_row[c];
            for (int f = 0; f < out->clip.num_frames(); ++f) out->source_rows.push_back(first + f);
            return out;
          },
          py::arg("name"), "A stored clip (on the database's skeleton), by name or file name.")
      .def(
          "row",
          [](Database& d, const std::string& clip, int frame) {
            const int c = d.clip_index(clip);
            if (frame < 0 || frame >= d.info().clip_frames[c])
              raise("frame " + std::to_string(frame) + " is not in clip '" + d.info().clips[c] + "'", d.path());
            return d.info().clip_first_row[c] + frame;
          },
          py::arg("clip"), py::arg("frame"), "The row of a clip's frame (rows number every frame of every clip, in clip order).")
      .def(
          "clip_frame",
          [](Database& d, int row) {
            if (row < 0 || row >= d.info().frames)
              raise("row " + std::to_string(row) + " is not in the database (" + std::to_string(d.info().frames) + " rows)", d.path());
            const int c = d.loaded().clip_of(row);
            return py::make_tuple(d.info().clips[c], row - d.info().clip_first_row[c]);
          },
          py::arg("row"), "(clip name, frame) of a row.")
      .def(
          "transitions",
          [](Database& d, const std::string& clip, int frame, double min_probability) {
            std::vector<TransitionChoice> t;
            {
              py::gil_scoped_release unlocked;
              auto r = transitions_at(d.path(), clip, frame, min_probability);
              if (!r) throw Raised{r.error()};
              t = std::move(r).value();
            }
            py::list out;
            for (const TransitionChoice& c : t)
              out.append(
                  py::dict(py::arg("clip") = c.clip, py::arg("frame") = c.frame, py::arg("probability") = c.probability, py::arg("distance") = c.distance));
            return out;
          },
          py::arg("clip"), py::arg("frame"), py::arg("min_probability") = 0.0,
          "The transitions leaving frame `frame` of `clip`, best first (as `segue transitions`): dicts of clip, frame, probability, distance.")
      .def(
          "transition_arrays",
          [](Database& d) {
            const MotionDatabase& db = d.loaded();
            const std::size_t n = db.transitions.size();
            py::array_t<int> from(static_cast<py::ssize_t>(n)), to(static_cast<py::ssize_t>(n));
            py::array_t<float> distance(static_cast<py::ssize_t>(n)), probability(static_cast<py::ssize_t>(n));
            for (std::size_t k = 0; k < n; ++k) {
              from.mutable_data()[k] = db.transitions[k].from;
              to.mutable_data()[k] = db.transitions[k].to;
              distance.mutable_data()[k] = db.transitions[k].distance;
              probability.mutable_data()[k] = db.transitions[k].probability;
            }
            return py::dict(py::arg("from_row") = from, py::arg("to_row") = to, py::arg("distance") = distance, py::arg("probability") = probability);
          },
          "Every transition as arrays sorted by (from_row, to_row): from_row, to_row (int32), distance, probability (float32).")
      .def(
          "matrix",
          [](Database& d) {
            auto v = unwrap(transition_matrix(d.path()));
            const auto C = static_cast<py::ssize_t>(d.info().clips.size());
            py::array_t<long long> a({C, C});
            std::copy(v.begin(), v.end(), a.mutable_data());
            return a;
          },
          "Transitions from clip a to clip b at [a, b], clips in row order (as `segue graph`).")
      .def_property_readonly(
          "contacts", [](Database& d) { return array_of(d.loaded().contacts); }, "Per row: foot contacts, bit 0 left, bit 1 right (uint8).")
      .def_property_readonly(
          "component", [](Database& d) { return array_of(d.loaded().component); }, "Per row: 0 in the largest strongly connected component (int32).")
      .def_property_readonly(
          "clusters", [](Database& d) { return array_of(d.loaded().cluster); }, "Per row: its pose cluster (Lee et al. 2002's higher layer), int32.")
      .def_property_readonly(
          "num_clusters", [](Database& d) { return d.loaded().clusters; }, "How many pose clusters (segue clusters).")
      .def_property_readonly(
          "match_features",
          [](Database& d) {
            const MotionDatabase& db = d.loaded();
            const std::size_t rows = static_cast<std::size_t>(db.info.frames), V = rows ? db.match_features.size() / rows : 0;
            py::array_t<float> a({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(V)});
            std::copy(db.match_features.begin(), db.match_features.end(), a.mutable_data());
            return a;
          },
          "Per row: the raw motion-matching features (rows x values, float32; the schema is info['parameters']['match']).")
      .def_property_readonly(
          "tags",
          [](Database& d) {
            py::list out;
            for (const TagRange& t : unwrap(read_tags(d.path())))
              out.append(py::dict(py::arg("clip") = t.clip, py::arg("frames") = py::make_tuple(t.first, t.last + 1), py::arg("tag") = t.tag));
            return out;
          },
          "Tags on frame ranges as dicts of clip, frames (first, end: end one past the last, as `segue tag --frames A:B`) and tag.");
}

// What changes it: tags, clips added, a new threshold.
void bind_database_edits(DatabaseClass& cls) {
  cls.def(
         "tag",
         [](Database& d, const std::string& clip, const std::string& tag, const py::object& frames, bool remove) {
           const int c = d.clip_index(clip);
           const int n = d.info().clip_frames[static_cast<std::size_t>(c)];
           int first = 0, end = n;
           if (!frames.is_none()) {
             // (A, B) as `segue tag --frames A:B`: B one past the last, either None (the start, the end) or negative (from the end).
             const auto t = frames.cast<py::tuple>();
             if (t.size() != 2) raise("tag: frames=(first, end), end one past the last frame");
             const auto side = [n](py::handle v, int empty) { return v.is_none() ? empty : v.cast<int>() < 0 ? n + v.cast<int>() : v.cast<int>(); };
             first = side(t[0], 0);
             end = side(t[1], n);
             if (first < 0 || end > n || first >= end)
               raise("tag: frames=(" + std::to_string(first) + ", " + std::to_string(end) + ") selects no frames of clip '" + clip + "' (frames 0.." +
                     std::to_string(n - 1) + ")");
           }
           Result<DatabaseInfo> r = Error("");
           {
             py::gil_scoped_release unlocked;
             r = tag_database(d.path(), TagRange{clip, first, end - 1, tag}, remove);
           }
           d.reread(unwrap(std::move(r)));
         },
         py::arg("clip"), py::arg("tag"), py::kw_only(), py::arg("frames") = py::none(), py::arg("remove") = false,
         "Tag frames of a clip (as `segue tag`): exclude (never played), no-enter (no transition lands there) or any tag for synth's tags=. "
         "frames=(first, end) as `segue tag --frames A:B` (end one past the last; None or negative as there); default: the whole clip.")
      .def(
          "add",
          [](Database& d, const std::vector<std::string>& files, const py::object& progress, int jobs, bool full_scan) {
            Progress p{progress, nullptr};
            DatabaseOptions o;
            o.transitions.threads = jobs;
            o.full_scan = full_scan;
            o.progress = p.function();
            o.cancelled = p.cancelled();
            Result<DatabaseInfo> r = Error("");
            {
              py::gil_scoped_release unlocked;
              r = add_to_database(d.path(), files, o);
            }
            p.rethrow();
            d.reread(unwrap(std::move(r)));
          },
          py::arg("files"), py::kw_only(), py::arg("progress") = py::none(), py::arg("jobs") = 0, py::arg("full_scan") = false,
          "Add clips (files or folders) with the options the database was built with; only the new pairs are scanned and the result equals a full build (as "
          "`segue add`).")
      .def(
          "prune",
          [](Database& d, double threshold, const py::object& sigma) {
            Result<DatabaseInfo> r = Error("");
            const double s = sigma.is_none() ? -1 : sigma.cast<double>();
            if (!sigma.is_none() && !(s > 0 && std::isfinite(s)))  // -1 was taken as "the stored rule"
              raise("prune: sigma must be a positive number (or None: the rule the database was built with)");
            {
              py::gil_scoped_release unlocked;
              r = prune_database(d.path(), threshold, s);
            }
            d.reread(unwrap(std::move(r)));
          },
          py::arg("threshold"), py::arg("sigma") = py::none(),
          "Re-threshold from the stored candidates, without a rebuild (as `segue prune`); sigma None keeps the rule it was built with.")
      .def("__repr__", [](const Database& d) {
        return "<segue.Database '" + d.path() + "': " + std::to_string(d.info().clips.size()) + " clips, " + std::to_string(d.info().frames) + " frames, " +
            std::to_string(d.info().transitions) + " transitions>";
      });
}
}  // namespace

void bind_database(py::module_& m) {
  DatabaseClass cls(m, "Database", "A motion database file (segue build): clips on one skeleton, the transitions between their frames, pose clusters, tags.");
  bind_database_contents(cls);
  bind_database_edits(cls);
  m.def(
      "build",
      [](const std::string& db_path, const std::vector<std::string>& files, const py::object& progress, int jobs, bool full_scan, const py::kwargs& options) {
        DatabaseOptions o = options_from(options);
        Progress p{progress, nullptr};
        o.transitions.threads = jobs;
        o.full_scan = full_scan;
        o.progress = p.function();
        o.cancelled = p.cancelled();
        Result<DatabaseInfo> r = Error("");
        {
          py::gil_scoped_release unlocked;
          r = build_database(db_path, files, o);
        }
        p.rethrow();
        DatabaseInfo info = unwrap(std::move(r));
        auto db = std::make_shared<Database>(db_path);
        db->reread(std::move(info));
        return db;
      },
      py::arg("db_path"), py::arg("files"), py::kw_only(), py::arg("progress") = py::none(), py::arg("jobs") = 0, py::arg("full_scan") = false,
      "Build a motion database from motion files or folders (as `segue build`). Options are the keys of `segue build --config` "
      "(threshold=0.2, sigma=None, sigma_rule='variation', keep=0.02, mirror=False, clusters=0, definition='humanoid', retarget=True, weights={...}, "
      "prune={...}, ...). "
      "progress(stage, done, total) is called as it goes; jobs: threads (0: every core). Returns the Database.");
  m.def(
      "open", [](const std::string& db_path) { return std::make_shared<Database>(db_path); }, py::arg("db_path"),
      "Open a motion database file (its contents are read on first use).");
  m.def(
      "build_options", []() { return from_json(options_to_json(DatabaseOptions{})); }, "Every build option and its default, as build() takes them.");
}

// For synth.cpp: the database's contents, shared with controllers made from it.
// A segue.Database, or a path (str or os.PathLike) opened as one; anything else a TypeError that
// says what is expected (pybind's own reads "Unable to cast Python instance to C++ type").
std::shared_ptr<const MotionDatabase> database_contents(py::handle db) {
  if (py::isinstance<Database>(db)) return db.cast<std::shared_ptr<Database>>()->shared();
  if (py::isinstance<py::str>(db) || py::hasattr(db, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(db));
    return Database(path).shared();
  }
  throw py::type_error("db: expected a segue.Database or the path of a motion database file, got " +
                       std::string(py::str(py::type::handle_of(db).attr("__name__"))));
}

}  // namespace segue::python
