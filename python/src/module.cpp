// vsrobust._vsrobust: the compiled half of the Python module (pybind11). The public functions,
// their signatures and docstrings are in vsrobust/__init__.py, which calls these; here the
// library does the work, with the GIL released while it simulates.
//
// Configurations cross as JSON (a dict, a JSON string, a file or a preset name), results as
// dicts of Python scalars and NumPy arrays. Trajectory and float column arrays are views of
// the C++ buffers (no copy); the integer and flag columns are converted to their dtypes.
// Exceptions map to the classes of vsrobust/_errors.py with the library's messages, which
// are the CLI's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vsrobust/error.hpp"
#include "vsrobust/expect.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/mpi_sweep.hpp"
#include "vsrobust/report.hpp"
#include "vsrobust/results.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/sensitivity.hpp"
#include "vsrobust/stats.hpp"
#include "vsrobust/summary.hpp"
#include "vsrobust/sweep.hpp"
#include "vsrobust/trial.hpp"
#include "vsrobust/version.hpp"
#include "vsrobust/worst.hpp"

#include "experiment/experiment_archive.hpp"  // src/: distribution_json, the experiment file's form

namespace py = pybind11;
using nlohmann::json;

namespace vsrobust::python {

namespace {

// ------------------------------------------------------------------- JSON <-> Python

py::object to_py(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return py::none();
    case json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case json::value_t::number_float:
      return py::float_(j.get<double>());
    case json::value_t::string:
      return py::str(j.get<std::string>());
    case json::value_t::array: {
      py::list l;
      for (const json& x : j) l.append(to_py(x));
      return std::move(l);
    }
    case json::value_t::object: {
      py::dict d;
      for (const auto& kv : j.items()) d[py::str(kv.key())] = to_py(kv.value());
      return std::move(d);
    }
    default:
      return py::none();
  }
}

// A Python value as JSON; `path` names it in a TypeError (a JSON pointer, as ConfigErrors do).
// The limits of a JSON text hold here too (a dict that contains itself is nested without end).
json from_py(py::handle o, const std::string& path, std::size_t depth = 0) {
  if (o.is_none()) return nullptr;
  const bool nested = py::isinstance<py::dict>(o) || py::isinstance<py::list>(o) ||
                      py::isinstance<py::tuple>(o) || py::isinstance<py::array>(o);
  if (nested && depth >= kMaxJsonDepth)
    throw ConfigError((path.empty() ? "/" : path) + ": nested deeper than the " +
                      std::to_string(kMaxJsonDepth) +
                      " levels of objects and arrays a JSON text may have");
  if (py::isinstance<py::bool_>(o) || py::isinstance(o, py::module_::import("numpy").attr("bool_")))
    return o.cast<bool>();
  if (py::isinstance<py::int_>(o)) {
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(o.ptr(), &overflow);
    if (overflow == 0) return static_cast<std::int64_t>(x);
    if (overflow > 0) {
      const unsigned long long u = PyLong_AsUnsignedLongLong(o.ptr());
      if (!PyErr_Occurred()) return static_cast<std::uint64_t>(u);
      PyErr_Clear();
    }
    throw py::value_error((path.empty() ? "/" : path) + ": integer out of range");
  }
  if (py::isinstance<py::float_>(o)) return o.cast<double>();
  if (py::isinstance<py::str>(o)) {
    std::string text = o.cast<std::string>();
    if (text.size() > kMaxJsonString)
      throw ConfigError((path.empty() ? "/" : path) + ": a string of " +
                        std::to_string(text.size()) + " bytes: longer than the " +
                        std::to_string(kMaxJsonString) + " bytes a string may have");
    return text;
  }
  if (py::isinstance<py::dict>(o)) {
    json j = json::object();
    for (const auto& kv : o.cast<py::dict>()) {
      if (!py::isinstance<py::str>(kv.first))
        throw py::type_error((path.empty() ? "/" : path) + ": keys must be strings, not " +
                             std::string(py::str(py::type::of(kv.first).attr("__name__"))));
      const std::string k = kv.first.cast<std::string>();
      j[k] = from_py(kv.second, path + "/" + k, depth + 1);
    }
    return j;
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o) || py::isinstance<py::array>(o)) {
    json j = json::array();
    std::size_t i = 0;
    for (py::handle x :
         py::iter(py::isinstance<py::array>(o) ? o.attr("tolist")()
                                               : py::reinterpret_borrow<py::object>(o)))
      j.push_back(from_py(x, path + "/" + std::to_string(i++), depth + 1));
    return j;
  }
  if (py::hasattr(o, "__index__"))
    return from_py(py::int_(py::reinterpret_borrow<py::object>(o)), path);  // NumPy integers
  if (py::hasattr(o, "__float__"))
    return py::float_(py::reinterpret_borrow<py::object>(o)).cast<double>();  // NumPy floats
  throw py::type_error((path.empty() ? "/" : path) + ": cannot be given as JSON (a " +
                       std::string(py::str(py::type::of(o).attr("__name__"))) + ")");
}

// An experiment from what the Python API accepts (vsrobust/__init__.py has sorted out which):
// kind "json" (a dict), "text" (JSON text), "file" (a path), "preset", "default".
json experiment_source(const std::string& kind, py::handle value) {
  if (kind == "json") return from_py(value, "");
  if (kind == "text") return parse_json_text(value.cast<std::string>(), "<string>");
  if (kind == "file") return experiment_file_json(value.cast<std::string>());  // or a results file
  if (kind == "preset") return preset_json(value.cast<std::string>());
  return default_sweep_json();
}

// The experiment as the CLI loads it: the "expect" list (the CI gate's) checked and set aside.
struct Loaded {
  json config;
  std::vector<Expectation> expect;
};
Loaded load(const std::string& kind, py::handle value) {
  Loaded l;
  l.config = experiment_source(kind, value);
  l.expect = take_expectations(l.config);
  return l;
}

// ------------------------------------------------------------------- rows and arrays

py::object column_py(const Column& c, double v) {
  if (!column_code_names(c.name).empty()) return py::str(column_code_name(c.name, v));
  switch (c.type) {
    case ColumnType::u8:
      return py::bool_(v != 0);
    case ColumnType::i32:
    case ColumnType::i64:
      return py::int_(static_cast<std::int64_t>(v));
    case ColumnType::f64:
      break;
  }
  return py::float_(v);
}

// A row as a dict with the /trials column names: enums by name, flags as bool, NaN kept.
py::dict row_dict(const TrialRow& r) {
  py::dict d;
  const auto& cols = trial_columns();
  for (std::size_t i = 0; i < cols.size(); ++i)
    d[cols[i].name] = column_py(cols[i], column_value(r, i));
  return d;
}

// A view of `n` rows of `cols` doubles at `data`, kept alive by `owner`.
template <class T>
py::array view(const std::vector<T>& v, std::vector<py::ssize_t> shape, py::handle owner) {
  static_assert(sizeof(T) % sizeof(double) == 0, "rows of doubles without padding");
  shape.insert(shape.begin(), static_cast<py::ssize_t>(v.size()));
  if (v.empty()) return py::array_t<double>(shape);
  return py::array_t<double>(shape, reinterpret_cast<const double*>(v.data()), owner);
}

static_assert(sizeof(Vector4d) == 4 * sizeof(double));
static_assert(sizeof(Vector3d) == 3 * sizeof(double));
// Pixels of N points per row, n x N x 2 (each row holds its own N points: copied, not a
// view); a row with fewer (no frame taken at its step, a stop before the first image): NaN.
py::array_t<double> pixels_array(const std::vector<std::vector<Eigen::Vector2d>>& rows,
                                 py::ssize_t N) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> a({n, N, static_cast<py::ssize_t>(2)});
  auto m = a.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& row = rows[static_cast<std::size_t>(i)];
    for (py::ssize_t j = 0; j < N; ++j) {
      const bool has = j < static_cast<py::ssize_t>(row.size());
      m(i, j, 0) = has ? row[static_cast<std::size_t>(j)].x() : std::nan("");
      m(i, j, 1) = has ? row[static_cast<std::size_t>(j)].y() : std::nan("");
    }
  }
  return a;
}

py::dict trajectory_dict(std::unique_ptr<Trajectory> tr, py::ssize_t n_points) {
  Trajectory* t = tr.get();
  py::capsule owner(tr.release(), [](void* p) { delete static_cast<Trajectory*>(p); });
  py::dict d;
  d["t"] = view(t->t, {}, owner);
  d["q"] = view(t->q, {4}, owner);
  d["qhat"] = view(t->q_hat, {4}, owner);
  d["e"] = view(t->e, {3}, owner);
  d["v"] = view(t->v, {3}, owner);
  d["omega"] = view(t->omega, {3}, owner);
  d["pixels"] = pixels_array(t->pixels, n_points);
  d["pixels_measured"] = pixels_array(t->pixels_measured, n_points);
  d["V"] = view(t->V, {}, owner);
  return d;
}

// A vector of doubles as a NumPy array that owns it (no copy).
py::array owned(std::vector<double>&& v) {
  auto* p = new std::vector<double>(std::move(v));
  py::capsule owner(p, [](void* x) { delete static_cast<std::vector<double>*>(x); });
  return py::array_t<double>({static_cast<py::ssize_t>(p->size())}, p->data(), owner);
}

// ------------------------------------------------------------------- the API

const TrialSampler& checked_trial(const Experiment& e, std::unique_ptr<TrialSampler>& holder,
                                  std::int64_t trial) {
  holder = std::make_unique<TrialSampler>(e);
  if (trial < 0 || trial >= holder->trials())
    throw ConfigError("trial = " + std::to_string(trial) +
                      ": must be >= 0 and < trials = " + std::to_string(holder->trials()));
  return *holder;
}

py::object validate(const std::string& kind, py::handle value) {
  const Loaded l = load(kind, value);
  const Experiment e = load_experiment(l.config);
  const TrialSampler sampler(e);
  check_initial_poses(e, sampler);
  return to_py(to_json(e));
}

py::object simulate(const std::string& kind, py::handle value, std::int64_t trial,
                    std::optional<std::string> controller, int record_every, bool record) {
  const Loaded l = load(kind, value);
  Experiment e = load_experiment(l.config);
  if (record_every < 1)
    throw ConfigError("record_every = " + std::to_string(record_every) + ": must be >= 1");
  std::unique_ptr<TrialSampler> holder;
  const TrialSampler& sampler = checked_trial(e, holder, trial);
  ControllerKind law = e.controllers.front();
  if (controller) {
    bool found = false;
    std::string names;
    for (ControllerKind k : e.controllers) {
      names += std::string(names.empty() ? "" : ", ") + name_of(k);
      if (*controller == name_of(k)) {
        law = k;
        found = true;
      }
    }
    if (!found)
      throw ConfigError("controller = \"" + *controller + "\": the experiment's controllers are " +
                        names);
  }
  e.record.every = record_every;  // what is recorded, not what is simulated
  if (record) check_trial_footprint(e, record_every, "");  // refused above the machine's memory
  auto tr = std::make_unique<Trajectory>();
  TrialRow row;
  {
    py::gil_scoped_release nogil;
    row = run_trial(e, sampler, trial, record ? tr.get() : nullptr, law);
  }
  py::dict d;
  d["row"] = row_dict(row);
  d["config"] = to_py(to_json(e));
  const PixelSet p_star = desired_pixels(trial_scene(e, row.in));  // the trial's own camera
  const auto n_points = static_cast<py::ssize_t>(p_star.size());
  d["trajectory"] =
      record ? py::object(trajectory_dict(std::move(tr), n_points)) : py::object(py::none());
  py::array_t<double> ps({n_points, static_cast<py::ssize_t>(2)});
  auto m = ps.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n_points; ++i)
    for (py::ssize_t k = 0; k < 2; ++k) m(i, k) = p_star[static_cast<int>(i)](k);
  d["p_star"] = ps;
  return d;
}

py::object conditions(const std::string& kind, py::handle value, std::int64_t trial) {
  const Loaded l = load(kind, value);
  const Experiment e = load_experiment(l.config);
  std::unique_ptr<TrialSampler> holder;
  const TrialSampler& sampler = checked_trial(e, holder, trial);
  const TrialRow row = condition_row(e, sampler.sample(trial));
  const py::dict all = row_dict(row);
  py::dict d;
  const json which = conditions_json(row);  // the condition columns, in the column table's order
  for (const Column& c : trial_columns())
    if (which.contains(c.name)) d[c.name] = all[c.name];
  return d;
}

py::object conditions_box_py(const std::string& kind, py::handle value, int budget) {
  const Experiment e = load_experiment(load(kind, value).config);
  json j;
  {
    py::gil_scoped_release release;
    j = conditions_box_json(conditions_box(e, budget));
  }
  return to_py(j);
}

py::object worst_py(const std::string& kind, py::handle value, const std::string& objective,
                    const std::string& output, int budget, std::int64_t trials,
                    const std::string& against, std::int64_t stream_trial,
                    std::optional<std::string> controller, bool force) {
  const Experiment e = load_experiment(load(kind, value).config);
  WorstOptions o;
  o.objective = objective;
  o.budget = budget;
  o.stream_trial = stream_trial;
  o.controller = e.controllers.front();
  if (controller) {
    const auto c = enum_from_name<ControllerKind>(*controller);
    if (!c) throw ConfigError("controller = \"" + *controller + "\": not a control law");
    o.controller = *c;
  }
  worst_objective(objective, e);
  json j;
  {
    py::gil_scoped_release release;
    j = worst_json(run_worst(e, o, trials, against, output, force).comparison);
  }
  return to_py(j);
}

py::object run(const std::string& kind, py::handle value, const std::string& output,
               std::int64_t threads, bool resume, bool force, std::optional<std::int64_t> trials,
               std::int64_t block, py::object progress) {
  Loaded l = load(kind, value);
  if (trials) {  // the CLI's --trials range
    if (*trials < 1 || *trials > kMaxTrials)
      throw ConfigError("trials = " + std::to_string(*trials) +
                        ": must be >= 1 and <= " + std::to_string(kMaxTrials));
    l.config["trials"] = *trials;
  }
  const Experiment e = load_experiment(l.config);
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> raised;  // a KeyboardInterrupt or the callback's error
  RunOptions o;
  o.output = output;
  // Out of int's range: a value check_run_options refuses (its message names the value given
  // only when it fits).
  o.threads = static_cast<int>(std::clamp<std::int64_t>(threads, -1, kMaxThreads + 1));
  o.resume = resume;
  o.force = force;
  o.block = block;
  o.stop = &stop;
  if (threads != o.threads)
    throw ConfigError("threads = " + std::to_string(threads) +
                      ": must be >= 0 and <= " + std::to_string(kMaxThreads));
  check_run_options(o);  // before the sweep starts (it checks again)
  // Called by the sweep before the first block and after each committed block, in this
  // thread, without the GIL: take it, let Python run its signal handlers (Ctrl-C raises
  // KeyboardInterrupt there), report progress; an exception stops the sweep at this block
  // boundary, and is raised once run_sweep has closed the file.
  o.progress = [&](std::int64_t done, std::int64_t total) {
    py::gil_scoped_acquire gil;
    if (raised) return;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) progress(done, total);
    } catch (py::error_already_set& err) {
      raised.emplace(std::move(err));
      stop.store(true);
    }
  };
  RunOutcome out;
  {
    py::gil_scoped_release nogil;
    out = run_sweep(e, o);
  }
  o.progress = nullptr;
  py::dict d;
  d["output"] = output;
  d["trials"] = out.trials;
  d["total"] = TrialSampler(e).trials();
  d["interrupted"] = out.interrupted;
  d["stopped_early"] = out.stopped_early;
  d["seconds"] = out.seconds;
  if (raised) {
    if (!raised->matches(PyExc_KeyboardInterrupt))
      throw std::move(*raised);  // the callback's error
    // Ctrl-C: the rows committed before it are in the file, which --resume continues.
    const py::object interrupted =
        py::module_::import("vsrobust._errors")
            .attr("Interrupted")("interrupted: " + std::to_string(out.trials) +
                                     " trials committed to " + output +
                                     "; continue with vsrobust.run(..., resume=True)",
                                 d);
    PyErr_SetObject(interrupted.get_type().ptr(), interrupted.ptr());
    throw py::error_already_set();
  }
  return std::move(d);
}

// The committed rows of /trials and the names of the code columns as the file gives them
// (opening the file registers the control laws it names that this program lacks: a law the
// writing program registered reads by its name).
py::object read_trials(const std::string& path) {
  const ResultsReader r(path);
  py::dict columns, names;
  for (const Column& c : trial_columns()) {
    if (!r.has_column(c.name)) continue;
    py::object a = owned(r.column(c.name));
    if (c.type != ColumnType::f64)
      a = a.attr("astype")(c.type == ColumnType::u8 ? "bool" : column_dtype(c.type));
    columns[c.name] = a;
    if (const auto code_names = column_code_names(c.name); !code_names.empty())
      names[c.name] = code_names;
  }
  py::dict d;
  d["columns"] = columns;
  d["names"] = names;
  return std::move(d);
}

// The margins of (47) and (49) per committed row, as the summary's table "margins" has them.
py::dict margins(const std::string& path) {
  const ResultsReader r(path);
  py::dict d;
  for (NamedSeries& s : margin_series(read_trial_table(r, margin_columns())))
    d[py::str(s.name)] = owned(std::move(s.values));
  return d;
}

py::dict info_dict(const ResultsReader& r) {
  py::dict d;
  d["rows"] = r.rows();
  d["trials"] = r.trials();
  d["controllers"] = r.controllers();
  d["complete"] = r.complete();
  d["in_progress"] = r.in_progress();
  d["writer_pid"] = r.writer_pid() ? py::object(py::int_(*r.writer_pid())) : py::object(py::none());
  d["format_version"] = r.format_version();
  d["seed"] = r.seed();
  d["config"] = to_py(json::parse(r.config()));
  const auto sampled = r.text_attribute("sampled_parameters");
  d["sampled_parameters"] = sampled ? to_py(json::parse(*sampled)) : py::object(py::none());
  d["trajectories"] = r.trajectory_names();
  return d;
}

py::object results_info(const std::string& path) { return info_dict(ResultsReader(path)); }

// `vsrobust check`: the validation, then every chunk and trajectory dataset read (FileError
// naming the first that fails).
py::object check(const std::string& path) {
  const ResultsReader r(path);
  VerifyReport v;
  {
    py::gil_scoped_release nogil;
    v = r.verify();
  }
  py::dict d = info_dict(r);
  d["chunks"] = v.chunks;
  d["trajectory_datasets"] = v.trajectory_datasets;
  d["uncommitted_rows"] = v.uncommitted_rows;
  return std::move(d);
}

// /trajectories/<name>: each dataset as a NumPy array of its shape.
py::object read_trajectory(const std::string& path, const std::string& name) {
  const ResultsReader r(path);
  py::dict d;
  for (TrajectoryDataset& t : r.trajectory(name)) {
    std::vector<py::ssize_t> shape(t.shape.begin(), t.shape.end());
    d[py::str(t.name)] = owned(std::move(t.values)).attr("reshape")(py::tuple(py::cast(shape)));
  }
  return std::move(d);
}

// The experiment with the CLI's --set overrides applied (as JSON: nothing is validated here).
py::object with_overrides(const std::string& kind, py::handle value,
                          const std::vector<std::string>& assignments) {
  json j = experiment_source(kind, value);
  for (const std::string& a : assignments) apply_override(j, a);
  return to_py(j);
}

// The experiment's sampled quantities in sampler order: column name and distribution (as the
// experiment file writes it).
py::object sampled_parameters(const std::string& kind, py::handle value) {
  const Experiment e = load_experiment(load(kind, value).config);
  py::list l;
  for (const Dimension& dim : sampled_dimensions(e)) {
    py::dict d;
    d["name"] = dim.name;
    d["distribution"] = to_py(decl::distribution_json(*dim.distribution));
    l.append(d);
  }
  return std::move(l);
}

py::object summarize_file(const std::string& path, const std::string& by, int bins,
                          bool equal_width, const std::vector<std::string>& expect) {
  const ResultsReader r(path);
  if (!by.empty() && column_index(by) < 0) {
    std::string list;
    for (const Column& c : trial_columns()) list += std::string(list.empty() ? "" : ", ") + c.name;
    throw ConfigError("by = " + by + ": no such column; columns are " + list);
  }
  if (bins < 1) throw ConfigError("bins = " + std::to_string(bins) + ": must be >= 1");
  SummaryOptions so;
  so.by = by;
  so.bins = bins;
  so.equal_width = equal_width;
  std::vector<Expectation> ex;
  for (std::size_t i = 0; i < expect.size(); ++i)
    ex.push_back(parse_expectation(expect[i], "expect[" + std::to_string(i) + "]"));
  SummaryVerdict v;
  {
    py::gil_scoped_release nogil;
    v = summarize_and_gate(r, so, ex, !ex.empty());
  }
  return to_py(to_json(v.doc));
}

// ------------------------------------------------------------------- exceptions

// Set the Python error `cls` of vsrobust/_errors.py (never throws: a translator must not).
void set_error(const char* cls, const std::string& message) {
  try {
    const py::object type = py::module_::import("vsrobust._errors").attr(cls);
    PyErr_SetObject(type.ptr(), py::str(message).ptr());
  } catch (py::error_already_set& err) {
    err.restore();
  }
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const FileExistsError& e) {
    set_error("FileError", std::string(e.what()) +
                               "; pass force=True to overwrite it or resume=True to continue it");
  } catch (const ConfigError& e) {
    set_error("ConfigError", e.what());
  } catch (const FileError& e) {
    set_error("FileError", e.what());
  } catch (const InputError& e) {
    set_error("InputError", e.what());
  } catch (const WriteError& e) {
    set_error("WriteError", e.what());
  }
}

}  // namespace

}  // namespace vsrobust::python

PYBIND11_MODULE(_vsrobust, m) {
  using namespace vsrobust::python;
  namespace v = vsrobust;
  m.doc() = "The compiled half of vsrobust (see the package vsrobust for the documented API).";
  py::register_exception_translator(&translate);
  m.attr("__version__") = v::version();
  m.attr("mpi_available") = v::mpi_available();
  m.attr("STATUS_NAMES") = v::enum_names<v::Status>();
  m.attr("CONTROLLER_NAMES") = v::enum_names<v::ControllerKind>();
  m.def("validate", &validate);
  m.def("simulate", &simulate);
  m.def("conditions", &conditions);
  m.def("conditions_box", &conditions_box_py);
  m.def("worst", &worst_py);
  m.def("run", &run);
  m.def("read_trials", &read_trials);
  m.def("margins", &margins);
  m.def("results_info", &results_info);
  m.def("check", &check);
  m.def("read_trajectory", &read_trajectory);
  m.def("sampled_parameters", &sampled_parameters);
  m.def("with_overrides", &with_overrides);
  m.def("sensitivity", [](const std::string& path, const std::string& output, int bootstrap) {
    v::SensitivityStudy s;
    {
      py::gil_scoped_release nogil;
      s = v::sensitivity_of(path, output, bootstrap);
    }
    return to_py(v::sensitivity_json(s.indices, output, s.groups));
  });
  m.def("summarize", &summarize_file);
  m.def("columns", [] { return to_py(v::columns_json()); });
  m.def("schema", [] { return to_py(v::experiment_schema()); });
  m.def("preset", [](const std::string& name) { return to_py(v::preset_json(name)); });
  m.def("wilson_interval", [](std::int64_t k, std::int64_t n, double z) {
    const v::Interval i = v::wilson_interval(k, n, z);
    return py::make_tuple(i.lo, i.hi);
  });
  m.def("clopper_pearson_interval", [](std::int64_t k, std::int64_t n, double alpha) {
    const v::Interval i = v::clopper_pearson_interval(k, n, alpha);
    return py::make_tuple(i.lo, i.hi);
  });
}
