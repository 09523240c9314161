// spinshear._core: the libraries' entry points for the package python/spinshear (docs/python.md).
// Everything here calls the libraries: the store's column reader and the --runs condition for
// the stores, the registry and the runner for a run, the analysis for the figure tables. The
// arrays are handed to numpy without a copy (each owns the vector it was read into).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "bindings.hpp"
#include "spinshear/analysis/campaign.hpp"
#include "spinshear/analysis/figures.hpp"
#include "spinshear/engine/measurement.hpp"
#include "spinshear/runner/execute_run.hpp"
#include "spinshear/schema/columns.hpp"
#include "spinshear/schema/merge.hpp"
#include "spinshear/schema/parameters.hpp"
#include "spinshear/schema/store.hpp"
#include "spinshear/version.hpp"
#include "summary_output.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
namespace sc = spinshear::schema;
namespace sa = spinshear::analysis;

namespace {

// A vector as a numpy array that owns it (no copy).
template <class Vector>
py::array_t<typename Vector::value_type> owned_array(Vector&& values) {
  using T = typename Vector::value_type;
  auto* owner = new Vector(std::move(values));
  py::capsule free_owner(owner, [](void* p) { delete static_cast<Vector*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(owner->size())},
                        {static_cast<py::ssize_t>(sizeof(T))}, owner->data(), free_owner);
}

// The units of a stored table's columns where the project defines them: the registry for the
// runs table's parameters, the observables' definitions for samples, docs/schema.md for the rest.
std::string unit_of(std::string_view table, const std::string& column) {
  if (table == "runs") {
    for (const auto& p : sc::parameters())
      if (p.column == column) return p.unit.empty() ? "1" : p.unit;
    if (column == "wall_seconds" || column == "cpu_seconds") return "s";
    if (column == "steps" || column.ends_with("_steps")) return "steps";
    return "";
  }
  if (table == "samples") {
    for (std::size_t k = 0; k < spinshear::engine::kObservableCount; ++k) {
      const auto o = static_cast<spinshear::engine::Observable>(k);
      if (spinshear::engine::name(o) == column) return std::string(spinshear::engine::unit(o));
    }
    if (column == "time") return "t";
    if (column == "strain") return "1";
    if (column == "max_overlap") return "a";
    if (column == "step") return "steps";
    return "";
  }
  if (table == "pair_distribution") return column == "r" ? "a" : column == "g" ? "1" : "";
  if (table == "profiles") {
    if (column == "y") return "a";
    if (column == "velocity_x" || column == "affine_velocity_x") return "a/t";
    if (column == "omega") return "1/t";
    if (column == "nu") return "1";
  }
  if (table == "run_results") {
    if (column == "max_overlap" || column == "g0_window" || column == "g0_peak_width") return "a";
    if (column == "profile_deviation") return "1";
  }
  return "";
}

// A table as [(name, values, missing or None, unit)]: values a numpy array (int64, float64) or
// a list of str; missing a numpy bool array where an integer or text column has NULLs.
py::list to_python(sc::ColumnTable&& table, std::string_view name) {
  py::list columns;
  for (auto& c : table.columns) {
    py::object values, missing = py::none();
    bool any_missing = false;
    for (const std::uint8_t m : c.missing) any_missing = any_missing || m != 0;
    if (any_missing) {
      std::vector<std::uint8_t> mask = std::move(c.missing);
      missing = owned_array(std::move(mask)).attr("astype")("bool");
    }
    switch (c.kind) {
      case sc::ColumnKind::integer:
        values = owned_array(std::move(c.integers));
        break;
      case sc::ColumnKind::real:
        values = owned_array(std::move(c.reals));
        break;
      case sc::ColumnKind::text:
        values = py::cast(c.texts);
        break;
    }
    const std::string unit = c.unit.empty() ? unit_of(name, c.name) : c.unit;
    columns.append(py::make_tuple(c.name, values, missing, unit));
  }
  return columns;
}

// A store opened read-only, as the commands open one (an archive on read-only media reads).
class Reader {
 public:
  explicit Reader(const fs::path& path) : path_(path) {
    if (!fs::exists(path))
      throw sc::StoreError(path, "no such file: give the path of a run store or campaign database");
    sc::StoreOptions options;
    options.read_only = true;
    options.create = false;
    store_ = std::make_unique<sc::Store>(path, options);
  }
  std::vector<std::int64_t> matching_runs(const std::string& where, double seconds) {
    return sa::matching_runs(*store_, path_, where, seconds);
  }
  py::list table(const std::string& name, const std::vector<std::int64_t>& runs) {
    sc::ColumnTable t;
    {
      py::gil_scoped_release release;
      t = sc::read_table(*store_, name, runs);
    }
    return to_python(std::move(t), name);
  }
  py::list collisions(const std::vector<std::int64_t>& runs,
                      const std::vector<std::string>& columns, unsigned threads) {
    sc::CollisionReadOptions options;
    options.columns = columns;
    options.threads = threads;
    sc::ColumnTable t;
    {
      py::gil_scoped_release release;
      t = sc::read_collisions(*store_, runs, options);
    }
    return to_python(std::move(t), "collisions");
  }
  bool has_table(const std::string& name) { return store_->has_table(name); }
  int schema_version() const { return store_->schema_version(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  std::unique_ptr<sc::Store> store_;
};

// A figure table's cells as one column: float64 when every cell is a number (NaN missing),
// int64 when every cell is an integer, else a list of str and None.
py::object column_values(const sa::Table& table, std::size_t column) {
  bool all_integers = true, all_numbers = true;
  for (const auto& row : table.rows()) {
    const sa::Cell& cell = row[column];
    if (std::holds_alternative<std::string>(cell)) all_numbers = all_integers = false;
    if (!std::holds_alternative<std::int64_t>(cell)) all_integers = false;
  }
  if (all_integers && !table.rows().empty()) {
    std::vector<std::int64_t> values;
    for (const auto& row : table.rows()) values.push_back(std::get<std::int64_t>(row[column]));
    return owned_array(std::move(values));
  }
  if (all_numbers) {
    std::vector<double> values;
    for (const auto& row : table.rows()) {
      const sa::Cell& cell = row[column];
      values.push_back(std::holds_alternative<double>(cell) ? std::get<double>(cell)
                       : std::holds_alternative<std::int64_t>(cell)
                           ? static_cast<double>(std::get<std::int64_t>(cell))
                           : std::numeric_limits<double>::quiet_NaN());
    }
    return owned_array(std::move(values));
  }
  py::list values;
  for (const auto& row : table.rows()) {
    const sa::Cell& cell = row[column];
    if (std::holds_alternative<std::string>(cell))
      values.append(std::get<std::string>(cell));
    else if (std::holds_alternative<double>(cell))
      values.append(std::get<double>(cell));
    else if (std::holds_alternative<std::int64_t>(cell))
      values.append(std::get<std::int64_t>(cell));
    else
      values.append(py::none());
  }
  return values;
}

py::dict table_to_python(const sa::Table& table) {
  py::list columns;
  for (std::size_t k = 0; k < table.columns().size(); ++k) {
    const sa::Column& c = table.columns()[k];
    columns.append(py::make_tuple(c.name, column_values(table, k), c.unit, c.description));
  }
  py::dict d;
  d["name"] = table.name();
  d["title"] = table.title();
  d["columns"] = columns;
  d["notes"] = table.notes;
  d["runs"] = table.run_ids;
  return d;
}

// The figure tables of `spinshear tables`, from the same analysis: the per-run table and every
// figure's tables, with what was skipped and why.
py::dict figure_tables(const std::vector<fs::path>& files, const std::string& where,
                       std::size_t theta_bins) {
  sa::LoadOptions options;
  options.runs_where = where;
  options.theta_bins = theta_bins;
  std::optional<sa::Campaign> campaign;
  std::optional<sa::Study> study;
  std::vector<sa::Figure> figures;
  std::optional<sa::Table> runs;
  {
    py::gil_scoped_release release;
    campaign.emplace(sa::load_campaign(files, options));
    study.emplace(sa::make_study(*campaign));
    runs.emplace(sa::runs_table(*study));
    figures = sa::build_figures(*study);
  }
  py::dict tables, skipped;
  tables[py::str(runs->name())] = table_to_python(*runs);
  for (const auto& f : figures) {
    if (!f.skipped.empty()) skipped[py::str("figure" + std::to_string(f.number))] = f.skipped;
    for (const auto& t : f.tables) tables[py::str(t.name())] = table_to_python(t);
  }
  py::dict d;
  d["tables"] = tables;
  d["skipped"] = skipped;
  d["notices"] = campaign->notices;
  return d;
}

std::string type_name(sc::ParameterType type) {
  switch (type) {
    case sc::ParameterType::real:
      return "real";
    case sc::ParameterType::count:
      return "count";
    case sc::ParameterType::flag:
      return "flag";
    case sc::ParameterType::choice:
      return "choice";
    case sc::ParameterType::interval:
      return "interval";
    case sc::ParameterType::path:
      return "path";
    case sc::ParameterType::fractions:
      return "fractions";
    case sc::ParameterType::table:
      return "table";
  }
  return "";
}

// The registry, for the keyword arguments of simulate and their documentation.
py::list parameters() {
  py::list list;
  for (const auto& p : sc::parameters()) {
    py::dict d;
    d["name"] = p.name;
    d["option"] = p.option;
    d["type"] = type_name(p.type);
    d["allowed"] = p.allowed();
    d["default"] = p.default_description();
    d["has_default"] = !std::holds_alternative<std::monostate>(p.default_value) ||
                       (!p.default_text.empty() && p.default_text != "—");
    d["unit"] = p.unit;
    d["help"] = p.help;
    d["group"] = p.group;
    d["choices"] = p.choices;
    d["needs_store"] = p.needs_store;
    d["campaign_only"] = false;
    d["json_key"] = p.json_key;
    d["column"] = p.column;
    list.append(d);
  }
  return list;
}

// The parameter a message is about, raised as spinshear.ParameterError (a ValueError).
PyObject* parameter_error = nullptr;

[[noreturn]] void raise_parameter_error(const std::string& parameter, const std::string& message) {
  py::object error = py::reinterpret_borrow<py::object>(parameter_error)(message);
  error.attr("parameter") = parameter;
  PyErr_SetObject(parameter_error, error.ptr());
  throw py::error_already_set();
}

// One run, as `spinshear simulate` runs it: the values are the text a command line would give,
// parsed and checked by the registry; the engine runs without the GIL; `progress(step, total)`
// is called about every 1000 steps and SIGINT (Ctrl-C) stops the engine at the next sample
// (with a store: after its checkpoint) and raises KeyboardInterrupt. Returns the JSON text of
// `simulate --json`.
std::string simulate(const std::map<std::string, std::string>& values, const std::string& db,
                     const std::optional<py::function>& progress,
                     const std::optional<py::function>& notice) {
  sc::ResolvedRun run;
  try {
    sc::GivenValues given;
    for (const auto& [name, text] : values) {
      const sc::Parameter* p = sc::find_parameter(name);
      if (p == nullptr) raise_parameter_error(name, "no parameter " + name);
      if (p->needs_store && db.empty())
        raise_parameter_error(name, name + " is written into a store: give db=FILE");
      given[name] = sc::parse_value(*p, text);
    }
    run = sc::resolve(given);
  } catch (const spinshear::engine::SceneError& e) {
    raise_parameter_error(e.key(), e.what());
  }
  const sc::RunSpec& spec = run.spec;
  spinshear::runner::ExecuteOptions options;
  options.checkpoint_every_steps = run.checkpoint_every_steps;
  options.checkpoint_seconds = run.checkpoint_seconds;
  std::optional<py::error_already_set> pending;  // raised by a callback or a signal handler
  bool stop = false;
  if (progress)
    options.on_progress = [&](const spinshear::runner::RunProgress& p) {
      py::gil_scoped_acquire gil;
      if (stop) return;
      try {
        (*progress)(p.step, p.total_steps);
      } catch (py::error_already_set& e) {
        pending.emplace(std::move(e));
        stop = true;
      }
    };
  if (notice)
    options.on_notice = [&](const std::string& text) {
      py::gil_scoped_acquire gil;
      try {
        (*notice)(text);
      } catch (py::error_already_set& e) {
        if (!pending) pending.emplace(std::move(e));
        stop = true;
      }
    };
  options.stop_requested = [&]() {
    if (stop) return true;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {  // Ctrl-C: Python's handler raised KeyboardInterrupt
      pending.emplace();
      stop = true;
    }
    return stop;
  };
  spinshear::runner::RunResult result;
  try {
    py::gil_scoped_release release;
    result = db.empty() ? spinshear::runner::simulate(spec, options)
                        : spinshear::runner::execute_run(spec, db, options);
  } catch (const spinshear::engine::SceneError& e) {
    raise_parameter_error(e.key(), e.what());
  }
  if (result.outcome == spinshear::runner::RunOutcome::interrupted) {
    const std::string where =
        "stopped at step " + std::to_string(result.steps) + " of " +
        std::to_string(spec.protocol.total_steps()) +
        (db.empty() ? std::string(": nothing was stored")
                    : ": the checkpoint is saved in " + db + ", call again to continue");
    if (pending && pending->matches(PyExc_KeyboardInterrupt)) {
      PyErr_SetString(PyExc_KeyboardInterrupt, ("spinshear.simulate " + where).c_str());
      throw py::error_already_set();
    }
    if (pending) {
      pending->restore();
      throw py::error_already_set();
    }
    throw std::runtime_error("spinshear.simulate " + where);
  }
  return spinshear::apps::simulate_json(spec, result, db).dump();
}

// Run stores into one campaign database, as `spinshear merge` merges a campaign folder's
// (schema::merge_store, then the keys renumbered by run id).
py::dict merge(const std::vector<fs::path>& stores, const fs::path& database) {
  sc::MergeReport total;
  {
    py::gil_scoped_release release;
    sc::Store campaign(database);
    sc::check_merge_target(campaign);
    for (const auto& store : stores) {
      const sc::MergeReport r = sc::merge_store(campaign, store);
      total.merged += r.merged;
      total.already_present += r.already_present;
      total.not_complete += r.not_complete;
      total.replaced += r.replaced;
      total.superseded += r.superseded;
    }
    if (total.merged + total.replaced + total.superseded > 0) sc::renumber_runs(campaign);
  }
  py::dict d;
  d["merged"] = total.merged;
  d["already_present"] = total.already_present;
  d["not_complete"] = total.not_complete;
  d["replaced"] = total.replaced;
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The C++ core of the spinshear package (use the package, not this module).";
  m.attr("__version__") = spinshear::code_version();

  // Translators are tried newest first: the derived error is registered after its base.
  const auto& store_error = py::register_exception<sc::StoreError>(m, "StoreError", PyExc_OSError);
  py::register_exception<sc::NotAStoreError>(m, "NotAStoreError", store_error.ptr());
  parameter_error = PyErr_NewException("spinshear.ParameterError", PyExc_ValueError, nullptr);
  m.attr("ParameterError") = py::reinterpret_borrow<py::object>(parameter_error);

  py::class_<Reader>(m, "Reader")
      .def(py::init<const fs::path&>(), py::arg("path"))
      .def("matching_runs", &Reader::matching_runs, py::arg("where"), py::arg("seconds"))
      .def("table", &Reader::table, py::arg("name"), py::arg("runs"))
      .def("collisions", &Reader::collisions, py::arg("runs"), py::arg("columns"),
           py::arg("threads"))
      .def("has_table", &Reader::has_table, py::arg("name"))
      .def_property_readonly("schema_version", &Reader::schema_version)
      .def_property_readonly("path", &Reader::path);
  m.def("figure_tables", &figure_tables, py::arg("files"), py::arg("where"), py::arg("theta_bins"));
  m.def("parameters", &parameters);
  m.def("merge", &merge, py::arg("stores"), py::arg("database"));
  spinshear::python::bind_campaign(m);
  m.def("simulate", &simulate, py::arg("values"), py::arg("db"), py::arg("progress"),
        py::arg("notice"));
}
