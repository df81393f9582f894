// The Python module `_sightline` (pybind11): the library's one pipeline (Part, plan_part,
// write_plan) behind a few classes. The pure-Python package `sightline` (python/sightline/)
// re-exports it with keyword signatures and unit parsing. Design: docs/python.md.
//
// - Zero copy: the points, normals, mesh arrays and the visibility matrix's index arrays are
//   numpy views of the library's own vectors; each view's base is the Python object that owns
//   the data (a Part, Mesh, Plan or SimulationResult), so the memory lives as long as any view.
// - Long calls (reading and preparing a part, simulating, planning) run in a worker thread while
//   the calling thread waits with the GIL released, waking every 50 ms to deliver progress
//   messages and to run Python's signal handlers; a KeyboardInterrupt (or an exception raised by
//   the progress callback) cancels the library's CancelToken and the worker stops within about a
//   second. Python is never called from the worker.
// - sightline::Error becomes ValueError (settings), FileNotFoundError (a missing file) or
//   RuntimeError (everything else: a corrupt file, "no plan: ..."), with the CLI's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <future>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/robot_programs.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/viewer/plan_file.hpp"
#include "sightline/viewer/render.hpp"
#include "sightline/viewer/viewer.hpp"

namespace py = pybind11;
using namespace sightline;

namespace {

// ---------------------------------------------------------------------------------------------
// Errors

/// The Python exception type for a library message.
PyObject* exception_for(const std::string& message) {
  const std::string missing = "no such file";
  if (message.size() >= missing.size() &&
      message.compare(message.size() - missing.size(), missing.size(), missing) == 0)
    return PyExc_FileNotFoundError;
  if (message.rfind("--", 0) == 0 || message.rfind("unknown ", 0) == 0 ||
      message.rfind("'", 0) == 0 || message.find(": no such cell") != std::string::npos ||
      message.find(": --faces") != std::string::npos)
    return PyExc_ValueError;  // a setting (named as the CLI spells it) or a unit that does not
                              // parse; "PART: --faces ..." is a face the part does not have
  return PyExc_RuntimeError;
}

/// Settings problems found before any work are ValueErrors whatever their text.
[[noreturn]] void raise_setting(const std::string& message) {
  throw py::value_error(message);
}

// ---------------------------------------------------------------------------------------------
// Running library calls off the GIL

class MessageQueue {
 public:
  void push(const std::string& m) {
    std::lock_guard lock(mutex_);
    messages_.push_back(m);
  }
  std::vector<std::string> take() {
    std::lock_guard lock(mutex_);
    return std::exchange(messages_, {});
  }

 private:
  std::mutex mutex_;
  std::vector<std::string> messages_;
};

/// Runs work(control) in a worker thread; the caller (holding the GIL) waits with the GIL
/// released, delivering progress messages to `progress` (a callable or None) and running signal
/// handlers every 50 ms. A Python exception on the calling thread (KeyboardInterrupt, or one
/// raised by `progress`) cancels the work, waits for the worker and propagates.
template <typename F>
auto run_blocking(const py::object& progress, F&& work) {
  using R = decltype(work(std::declval<const RunControl&>()));
  CancelToken token;
  MessageQueue queue;
  RunControl control;
  control.cancel = &token;
  const bool report = !progress.is_none();
  if (report) control.progress = [&queue](const std::string& m) { queue.push(m); };
  std::packaged_task<R()> task([&work, &control]() -> R { return work(control); });
  std::future<R> done = task.get_future();
  std::thread worker(std::move(task));
  auto deliver = [&] {
    if (!report) return;
    for (const std::string& m : queue.take()) progress(m);
  };
  try {
    for (;;) {
      bool ready = false;
      {
        py::gil_scoped_release release;
        ready = done.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
      }
      deliver();
      if (ready) break;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  } catch (...) {
    token.cancel();
    {
      py::gil_scoped_release release;
      worker.join();
    }
    throw;
  }
  worker.join();
  return done.get();  // rethrows the library's exception (translated by the registered translator)
}

// ---------------------------------------------------------------------------------------------
// Holders

/// A triangle mesh shared with numpy views (and with a Part, when it is the part's mesh).
struct PyMesh {
  std::shared_ptr<const TriangleMesh> mesh;
  std::optional<MeshStatistics> stats;  ///< when read from a file or taken from a part
  std::string units = "mm";             ///< of the vertex coordinates: "mm" or "m"
  std::string name = "mesh";            ///< the file, or "mesh"
};

struct PySimulation {
  SimulationResult result;
};

struct PyPlan {
  std::shared_ptr<Part> part;
  PartPlan plan;
};

/// A read-only numpy view of `rows` x `cols` elements of T at `data` (row stride `row_bytes`),
/// kept alive by `owner`.
template <typename T>
py::array view(const void* data, std::size_t rows, std::size_t cols, std::size_t row_bytes,
               const py::object& owner) {
  py::array a(py::dtype::of<T>(), std::vector<py::ssize_t>{py::ssize_t(rows), py::ssize_t(cols)},
              std::vector<py::ssize_t>{py::ssize_t(row_bytes), py::ssize_t(sizeof(T))},
              const_cast<void*>(data), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}
template <typename T>
py::array view1(const void* data, std::size_t n, const py::object& owner) {
  py::array a(py::dtype::of<T>(), std::vector<py::ssize_t>{py::ssize_t(n)},
              std::vector<py::ssize_t>{py::ssize_t(sizeof(T))}, const_cast<void*>(data), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(sizeof(std::array<std::uint32_t, 3>) == 3 * sizeof(std::uint32_t));

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

/// The visibility matrix as scipy.sparse.csc_matrix (points x views, bool data). The row
/// indices reach scipy as an int32 view of the library's uint32 array (no copy); the column
/// pointers as an int64 view of its uint64 array, which scipy narrows to int32 when the values
/// fit (a copy of views+1 entries); the data is a new array of nnz ones (one byte each).
py::object csc_matrix(const VisibilityMatrix& a, const py::object& owner) {
  if (a.num_points() > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw py::value_error("the visibility matrix has more than 2^31 rows");
  py::array indices = view1<std::int32_t>(a.row_indices().data(), a.nnz(), owner);
  py::array indptr = view1<std::int64_t>(a.col_ptr().data(), a.col_ptr().size(), owner);
  py::module_ np = py::module_::import("numpy");
  py::object data = np.attr("ones")(a.nnz(), py::arg("dtype") = np.attr("bool_"));
  py::module_ sparse = py::module_::import("scipy.sparse");
  return sparse.attr("csc_matrix")(py::make_tuple(data, indices, indptr),
                                   py::arg("shape") = py::make_tuple(a.num_points(), a.num_views()),
                                   py::arg("copy") = false);
}

// ---------------------------------------------------------------------------------------------
// Settings from the Python layer (SI values, already parsed)

InputUnits units_of(const std::string& u) {
  if (u == "mm") return InputUnits::kMillimetre;
  if (u == "m") return InputUnits::kMetre;
  raise_setting("--units must be mm or m, got '" + u + "'");
}

PartSettings part_settings(const py::dict& d) {
  PartSettings s;
  s.units = units_of(d["units"].cast<std::string>());
  s.fit_length = d["fit"].cast<double>();
  s.orient = d["orient"].cast<bool>();
  s.sensor = d["sensor"].cast<std::string>();
  s.delta_max = d["delta"].cast<double>();
  s.theta_max = d["theta_max"].cast<double>();
  const long long seed = d["seed"].cast<long long>();
  if (seed < 0) raise_setting("--seed must be >= 0, got " + std::to_string(seed));
  s.seed = std::uint64_t(seed);
  s.threads = d["threads"].cast<int>();
  s.chordal = d["chordal"].cast<double>();
  s.angular = d["angular"].cast<double>();
  for (const long long f : d["faces"].cast<std::vector<long long>>()) {
    if (f < 0 || f > std::numeric_limits<std::uint32_t>::max())
      raise_setting("--faces takes face ids >= 0 (as inspect lists them), got " +
                    std::to_string(f));
    s.faces.push_back(std::uint32_t(f));
  }
  if (auto why = s.validate(); !why.empty()) raise_setting(why);
  return s;
}

/// A non-negative count named as the CLI spells it.
std::uint64_t count(const py::dict& d, const char* key, const char* flag) {
  const long long v = d[key].cast<long long>();
  if (v < 0) raise_setting(std::string(flag) + " must be >= 0, got " + std::to_string(v));
  return std::uint64_t(v);
}

PlanSettings plan_settings(const py::dict& d) {
  PlanSettings s;
  try {
    s.method = parse_view_method(d["method"].cast<std::string>());
  } catch (const Error& e) {
    raise_setting(e.what());
  }
  s.kappa = d["kappa"].cast<double>();
  s.min_cov = d["min_cov"].cast<double>();
  s.delta_d = d["delta_d"].cast<double>();
  s.delta_beta = d["delta_beta"].cast<double>();
  s.refine_steps = d["refine"].cast<int>();
  s.refine_starts = d["refine_starts"].cast<int>();
  s.race_rounds = d["race_rounds"].cast<int>();
  s.climb_rounds = d["climb"].cast<int>();
  s.refine_sample = d["refine_sample"].cast<double>();
  s.refine_sample_cap = count(d, "refine_sample_cap", "--refine-sample-cap");
  s.depth_shift = d["depth_shift"].cast<double>();
  s.refine_shift = d["refine_shift"].cast<double>();
  s.refine_tilt = d["refine_tilt"].cast<double>();
  s.evaluation_views = d["eval_views"].cast<int>();
  s.coverage = d["coverage"].cast<double>();
  s.scp_rounds = count(d, "scp_rounds", "--scp-rounds");
  s.bound_nodes = count(d, "bound_nodes", "--bound-nodes");
  s.scp_time = d["scp_time"].cast<double>();
  s.tour_rounds = count(d, "tour_rounds", "--tour-rounds");
  s.tour_time = d["tour_time"].cast<double>();
  s.certify = d["certify"].cast<bool>();
  s.certify_time = d["certify_time"].cast<double>();
  const std::string cm = d["certify_method"].cast<std::string>();
  if (cm == "branch-and-bound") {
    s.certify_method = ExactCoverMethod::kBranchAndBound;
  } else if (cm == "integer-program") {
    s.certify_method = ExactCoverMethod::kIntegerProgram;
  } else {
    raise_setting("--certify-method must be branch-and-bound or integer-program, got '" + cm + "'");
  }
  s.cell = d["cell"].cast<std::string>();
  s.capture_time = d["capture_time"].cast<double>();
  s.path_iterations = count(d, "path_iterations", "--path-iterations");
  s.path_time = d["path_time"].cast<double>();
  s.seed = count(d, "seed", "--seed");
  s.threads = d["threads"].cast<int>();
  if (auto why = s.validate(); !why.empty()) raise_setting(why);
  return s;
}

/// The PlanSettings defaults in the Python layer's names and SI units.
py::dict plan_defaults() {
  const PlanSettings s;
  py::dict d;
  d["method"] = std::string(to_string(s.method));
  d["kappa"] = s.kappa;
  d["min_cov"] = s.min_cov;
  d["delta_d"] = s.delta_d;
  d["delta_beta"] = s.delta_beta;
  d["refine"] = s.refine_steps;
  d["refine_starts"] = s.refine_starts;
  d["race_rounds"] = s.race_rounds;
  d["climb"] = s.climb_rounds;
  d["refine_sample"] = s.refine_sample;
  d["refine_sample_cap"] = s.refine_sample_cap;
  d["depth_shift"] = s.depth_shift;
  d["refine_shift"] = s.refine_shift;
  d["refine_tilt"] = s.refine_tilt;
  d["eval_views"] = s.evaluation_views;
  d["coverage"] = s.coverage;
  d["scp_rounds"] = s.scp_rounds;
  d["bound_nodes"] = s.bound_nodes;
  d["scp_time"] = s.scp_time;
  d["tour_rounds"] = s.tour_rounds;
  d["tour_time"] = s.tour_time;
  d["certify"] = s.certify;
  d["certify_time"] = s.certify_time;
  d["certify_method"] = std::string("branch-and-bound");
  d["cell"] = s.cell;
  d["capture_time"] = s.capture_time;
  d["path_iterations"] = s.path_iterations;
  d["path_time"] = s.path_time;
  d["seed"] = s.seed;
  d["threads"] = s.threads;
  return d;
}

py::dict part_defaults() {
  const PartSettings s;
  py::dict d;
  d["units"] = std::string("mm");
  d["fit"] = s.fit_length;
  d["orient"] = s.orient;
  d["sensor"] = s.sensor;
  d["delta"] = s.delta_max;
  d["theta_max"] = s.theta_max;
  d["seed"] = s.seed;
  d["threads"] = s.threads;
  d["chordal"] = s.chordal;
  d["angular"] = s.angular;
  return d;
}

/// The output file's folder must exist before any work starts (the library's check, as the CLI's).
void check_output_folder(const std::string& output) {
  try {
    io::check_output_path(output);
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Meshes

PyMesh mesh_from_arrays(const py::object& vertices_in, const py::object& triangles_in,
                        const std::string& units) {
  units_of(units);
  py::module_ np = py::module_::import("numpy");
  const py::array vertices = np.attr("asarray")(vertices_in);
  const py::array triangles = np.attr("asarray")(triangles_in);
  auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(vertices);
  if (!v || v.ndim() != 2 || v.shape(1) != 3)
    throw py::value_error("vertices must be an (n, 3) array of floats");
  const py::dtype tk = triangles.dtype();
  if (triangles.ndim() != 2 || triangles.shape(1) != 3 || (tk.kind() != 'i' && tk.kind() != 'u'))
    throw py::value_error("triangles must be an (m, 3) array of integers");
  auto t = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(triangles);
  auto mesh = std::make_shared<TriangleMesh>();
  const auto nv = std::size_t(v.shape(0));
  const auto nt = std::size_t(t.shape(0));
  mesh->vertices.resize(nv);
  const double* pv = v.data();
  for (std::size_t i = 0; i < nv; ++i)
    mesh->vertices[i] = Vec3(pv[3 * i], pv[3 * i + 1], pv[3 * i + 2]);
  mesh->triangles.resize(nt);
  const std::int64_t* pt = t.data();
  for (std::size_t f = 0; f < nt; ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::int64_t idx = pt[3 * f + std::size_t(k)];
      if (idx < 0 || std::uint64_t(idx) >= nv)
        throw py::value_error("mesh: face " + std::to_string(f) + " has index " +
                              std::to_string(idx) + " but the mesh has " + std::to_string(nv) +
                              " vertices");
      mesh->triangles[f][std::size_t(k)] = std::uint32_t(idx);
    }
  }
  for (std::size_t i = 0; i < nv; ++i)
    if (!mesh->vertices[i].allFinite())
      throw py::value_error("mesh: vertex " + std::to_string(i) + " has a non-finite coordinate");
  PyMesh out;
  out.mesh = std::move(mesh);
  out.units = units;
  return out;
}

PyMesh read_mesh(const std::string& path, const std::string& units, double fit, bool orient) {
  MeshLoadOptions o;
  o.units = units_of(units);
  o.fit_length = fit;
  o.orient = orient;
  PartSettings check;
  check.units = o.units;
  check.fit_length = fit;
  if (auto why = check.validate(); !why.empty()) raise_setting(why);
  MeshLoadResult r;
  {
    py::gil_scoped_release release;
    r = load_mesh(path, o);
  }
  PyMesh out;
  out.mesh = std::make_shared<TriangleMesh>(std::move(r.mesh));
  out.stats = r.stats;
  out.units = "m";
  out.name = path;
  return out;
}

PyMesh example_mesh(const std::string& shape) {
  std::optional<TriangleMesh> example = shapes::example(shape);
  if (!example)
    raise_setting("unknown example shape '" + shape + "' (" + std::string(shapes::kExampleNames) +
                  ")");
  TriangleMesh mesh = std::move(*example);
  mesh.transform(1000.0, Vec3::Zero());  // millimetres, as `sightline example` writes them
  PyMesh out;
  out.mesh = std::make_shared<TriangleMesh>(std::move(mesh));
  out.units = "mm";
  out.name = shape;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Parts

std::shared_ptr<Part> prepare_path(const std::string& path, const py::dict& settings,
                                   const py::object& progress) {
  const PartSettings s = part_settings(settings);
  return run_blocking(progress, [&](const RunControl& c) {
    return std::make_shared<Part>(Part::load(path, s, c));
  });
}

std::shared_ptr<Part> prepare_mesh(const PyMesh& mesh, const py::dict& settings,
                                   const std::string& name, const py::object& progress) {
  const PartSettings s = part_settings(settings);
  std::shared_ptr<const TriangleMesh> m = mesh.mesh;
  return run_blocking(progress, [&](const RunControl& c) {
    return std::make_shared<Part>(Part::from_mesh(*m, s, name, c));
  });
}

std::vector<Pose> poses_from(const py::array& positions, const py::array& quaternions) {
  auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(positions);
  auto q = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(quaternions);
  if (!p || p.ndim() != 2 || p.shape(1) != 3)
    throw py::value_error("positions must be an (n, 3) array (metres)");
  if (!q || q.ndim() != 2 || q.shape(1) != 4)
    throw py::value_error("quaternions must be an (n, 4) array (x, y, z, w)");
  if (p.shape(0) != q.shape(0))
    throw py::value_error("positions and quaternions must have the same number of rows");
  std::vector<Pose> poses;
  poses.reserve(std::size_t(p.shape(0)));
  const double* pp = p.data();
  const double* pq = q.data();
  for (py::ssize_t i = 0; i < p.shape(0); ++i) {
    const Vec3 pos(pp[3 * i], pp[3 * i + 1], pp[3 * i + 2]);
    const Quat quat(pq[4 * i + 3], pq[4 * i], pq[4 * i + 1], pq[4 * i + 2]);  // w, x, y, z
    if (!pos.allFinite() || !quat.coeffs().allFinite() || !(quat.norm() > 1e-12))
      throw py::value_error("view " + std::to_string(i) +
                            ": the position must be finite and the quaternion non-zero");
    poses.emplace_back(pos, quat);
  }
  return poses;
}

std::shared_ptr<PySimulation> simulate(const std::shared_ptr<Part>& part,
                                       const py::array& positions, const py::array& quaternions,
                                       int threads, const py::object& progress) {
  if (threads < 0) raise_setting("--threads must be >= 0 (0 = all cores)");
  const std::vector<Pose> poses = poses_from(positions, quaternions);
  return run_blocking(progress, [&](const RunControl& c) {
    SimulationOptions so;
    so.spec = part->spec();
    so.threads = threads;
    so.cancel = c.cancel;
    auto out = std::make_shared<PySimulation>();
    out->result = simulate_views(part->scene(), part->scanner(), poses, so);
    c.say("simulated " + std::to_string(poses.size()) + " views");
    return out;
  });
}

// ---------------------------------------------------------------------------------------------
// Plans

std::shared_ptr<PyPlan> plan(const std::shared_ptr<Part>& part, const py::dict& settings,
                             const py::object& progress, const std::string& output) {
  const PlanSettings s = plan_settings(settings);
  if (!output.empty()) check_output_folder(output);
  return run_blocking(progress, [&](const RunControl& c) {
    auto out = std::make_shared<PyPlan>();
    out->part = part;
    out->plan = plan_part(*part, s, c);
    if (!output.empty()) {
      throw_if_cancelled(c.cancel);
      write_plan(output, *part, out->plan);
      c.say("wrote " + output);
    }
    return out;
  });
}

const std::vector<std::size_t>& selected_views(const PyPlan& p) {
  static const std::vector<std::size_t> none;
  if (p.plan.cell_plan) return p.plan.cell_plan->ordered_views;
  if (p.plan.selection) return p.plan.selection->ordered;
  return none;
}

}  // namespace

PYBIND11_MODULE(_sightline, m) {
  m.doc() =
      "Sightline's C++ core (pybind11). Use the `sightline` package, which wraps these with "
      "keyword signatures and unit parsing; see docs/python.md.";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const Error& e) {
      PyErr_SetString(exception_for(e.what()), e.what());
    }
  });

  m.attr("__version__") = SIGHTLINE_VERSION;

  m.def(
      "parse_length", [](const std::string& t) { return parse_length(t); }, py::arg("text"),
      "'200mm', '0.2 m', '1cm' -> metres; a bare number in the text is millimetres (as on the "
      "command line). Raises ValueError.");
  m.def(
      "parse_angle", [](const std::string& t) { return parse_angle(t); }, py::arg("text"),
      "'70deg', '1.2rad' -> radians; a bare number in the text is degrees. Raises ValueError.");
  m.def(
      "parse_duration", [](const std::string& t) { return parse_duration(t); }, py::arg("text"),
      "'10s', '500ms', '2min' -> seconds; a bare number is seconds. Raises ValueError.");
  m.def("plan_defaults", &plan_defaults,
        "The defaults of every plan setting (the CLI's), in SI units and the Python names.");
  m.def("part_defaults", &part_defaults, "The defaults of every part setting, in SI units.");

  // --- Mesh
  py::class_<PyMesh, std::shared_ptr<PyMesh>>(
      m, "Mesh",
      "A triangle mesh. `vertices` (n, 3) float64 and `triangles` (m, 3) uint32 are read-only "
      "numpy views of the C++ arrays (no copy). `units` says what the coordinates are in "
      "('mm' or 'm'); `stats` is a dict of the mesh statistics when the mesh was read from a "
      "file (the plan document's input.mesh_stats), else None.")
      .def(py::init(&mesh_from_arrays), py::arg("vertices"), py::arg("triangles"),
           py::arg("units") = "mm",
           "A mesh from numpy arrays: vertices (n, 3) floats in `units` ('mm' or 'm'), "
           "triangles (m, 3) integer vertex indices (0-based). The arrays are copied once into "
           "the C++ mesh. Raises ValueError on a bad shape, an index out of range or a "
           "non-finite coordinate.")
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            const auto& me = self.cast<const PyMesh&>();
            return view<double>(me.mesh->vertices.data(), me.mesh->vertices.size(), 3, sizeof(Vec3),
                                self);
          },
          "(n, 3) float64 read-only view of the vertices, in `units`.")
      .def_property_readonly(
          "triangles",
          [](py::object self) {
            const auto& me = self.cast<const PyMesh&>();
            return view<std::uint32_t>(me.mesh->triangles.data(), me.mesh->triangles.size(), 3,
                                       3 * sizeof(std::uint32_t), self);
          },
          "(m, 3) uint32 read-only view of the triangles' vertex indices.")
      .def_property_readonly(
          "stats",
          [](const PyMesh& me) -> py::object {
            if (!me.stats) return py::none();
            return json_loads(mesh_statistics_document(*me.stats));
          },
          "Mesh statistics (dict) when read from a file or taken from a part, else None.")
      .def_property_readonly(
          "units", [](const PyMesh& me) { return me.units; }, "'mm' or 'm'.")
      .def_property_readonly(
          "name", [](const PyMesh& me) { return me.name; }, "The file it was read from, or 'mesh'.")
      .def_property_readonly(
          "area", [](const PyMesh& me) { return me.mesh->area(); },
          "Surface area in squared `units`.")
      .def(
          "save",
          [](const PyMesh& me, const std::string& path) {
            py::gil_scoped_release release;
            save_mesh_ply(path, *me.mesh);
          },
          py::arg("path"), "Writes the mesh as binary PLY (atomically), coordinates as they are.")
      .def("__len__", [](const PyMesh& me) { return me.mesh->triangles.size(); })
      .def("__repr__", [](const PyMesh& me) {
        return "<sightline.Mesh " + std::to_string(me.mesh->vertices.size()) + " vertices, " +
               std::to_string(me.mesh->triangles.size()) + " triangles, " + me.units + ">";
      });

  m.def("_read_mesh", &read_mesh, py::arg("path"), py::arg("units"), py::arg("fit"),
        py::arg("orient"));
  m.def("_example_mesh", &example_mesh, py::arg("shape"));

  // --- Simulation
  py::class_<PySimulation, std::shared_ptr<PySimulation>>(
      m, "SimulationResult",
      "Dense simulation of scanner poses: `visibility` (points x views scipy.sparse.csc_matrix), "
      "`visible_counts` per view, `rays_cast`, `candidates`, `seconds`.")
      .def_property_readonly(
          "visibility",
          [](py::object self) {
            return csc_matrix(self.cast<const PySimulation&>().result.visibility, self);
          },
          "Points x views scipy.sparse.csc_matrix (bool); its indices view the C++ array.")
      .def_property_readonly(
          "visible_counts",
          [](const PySimulation& s) {
            return py::array_t<std::int64_t>(
                py::ssize_t(s.result.visible_counts.size()),
                reinterpret_cast<const std::int64_t*>(s.result.visible_counts.data()));
          },
          "Points measured by each view (int64 array).")
      .def_property_readonly(
          "coverage", [](const PySimulation& s) { return s.result.visibility.total_coverage(); },
          "Fraction of the part's points measured by the views together.")
      .def_property_readonly(
          "rays_cast", [](const PySimulation& s) { return s.result.rays_cast; },
          "Occlusion queries issued.")
      .def_property_readonly(
          "candidates", [](const PySimulation& s) { return s.result.candidates; },
          "Point-device pairs that passed the cheap tests.")
      .def_property_readonly(
          "seconds", [](const PySimulation& s) { return s.result.seconds; }, "Wall time.")
      .def("_indices_address", [](const PySimulation& s) {
        return reinterpret_cast<std::uintptr_t>(s.result.visibility.row_indices().data());
      });

  // --- Part
  py::class_<Part, std::shared_ptr<Part>>(
      m, "Part",
      "A prepared part: the cleaned, scaled mesh (metres), its surface points and normals, the "
      "sensor and the spec, the ray caster. Make one with sightline.prepare(). `points` and "
      "`normals` are read-only (n, 3) float64 views of the C++ arrays (no copy).")
      .def_property_readonly(
          "points",
          [](py::object self) {
            const auto& p = self.cast<const Part&>().points();
            return view<double>(p.positions.data(), p.size(), 3, sizeof(Vec3), self);
          },
          "(n, 3) float64 read-only view of the surface points (metres).")
      .def_property_readonly(
          "normals",
          [](py::object self) {
            const auto& p = self.cast<const Part&>().points();
            return view<double>(p.normals.data(), p.normals.size(), 3, sizeof(Vec3), self);
          },
          "(n, 3) float64 read-only view of the unit normals.")
      .def_property_readonly(
          "point_triangles",
          [](py::object self) {
            const auto& p = self.cast<const Part&>().points();
            return view1<std::uint32_t>(p.triangles.data(), p.triangles.size(), self);
          },
          "(n,) uint32 read-only view: the mesh triangle each point lies on.")
      .def_property_readonly(
          "mesh",
          [](const std::shared_ptr<Part>& part) {
            PyMesh out;
            out.mesh = std::shared_ptr<const TriangleMesh>(part, &part->mesh());
            out.stats = part->mesh_stats();
            out.units = "m";
            out.name = part->name();
            return out;
          },
          "The part's cleaned, scaled mesh (metres), sharing the part's memory.")
      .def_property_readonly(
          "name", [](const Part& p) { return p.name(); },
          "The mesh path, or the name given to prepare().")
      .def_property_readonly(
          "scanner", [](const Part& p) { return p.scanner().name; }, "The sensor's name.")
      .def_property_readonly(
          "delta", [](const Part& p) { return p.spec().delta_max; }, "delta_max (m).")
      .def_property_readonly(
          "theta_max", [](const Part& p) { return p.spec().theta_max; }, "theta_max (rad).")
      .def_property_readonly(
          "sampling_seconds", [](const Part& p) { return p.sampling().seconds; },
          "Wall time of the surface sampling.")
      .def_property_readonly(
          "mesh_stats",
          [](const Part& p) { return json_loads(mesh_statistics_document(p.mesh_stats())); },
          "Mesh statistics (dict, as in plan.json input.mesh_stats).")
      .def_property_readonly(
          "faces", [](const Part& p) { return json_loads(part_faces_document(p)); },
          "Per CAD face (list of dicts by id, as plan.json input.faces): id, surface, area_m2 "
          "(exact), mesh_area_m2, triangles, points, target (in faces=), solid; [] for a mesh "
          "without faces. Plan.faces adds the coverage by the selected views.")
      .def_property_readonly(
          "point_faces",
          [](py::object self) {
            const auto& f = self.cast<const Part&>().point_faces();
            return view1<std::uint32_t>(f.data(), f.size(), self);
          },
          "(n,) uint32 read-only view: the face of each point (empty without faces).")
      .def_property_readonly(
          "cad",
          [](const Part& p) -> py::object {
            if (p.cad().format.empty()) return py::none();
            return json_loads(cad_input_document(p.cad()));
          },
          "How the CAD file was read (dict, as plan.json input.cad: format, file_unit, solids, "
          "..., dropped_faces, chordal_m, angular_deg, warnings), or None for a mesh.")
      .def_property_readonly(
          "warnings", [](const Part& p) { return p.warnings(); },
          "The warnings given while preparing the part (one line each, naming the file).")
      .def("__len__", [](const Part& p) { return p.points().size(); })
      .def("__repr__",
           [](const Part& p) {
             return "<sightline.Part " + p.name() + ": " + std::to_string(p.points().size()) +
                    " points, sensor " + p.scanner().name + ">";
           })
      .def("_points_address",
           [](const Part& p) {
             return reinterpret_cast<std::uintptr_t>(p.points().positions.data());
           })
      .def("_simulate", &simulate, py::arg("positions"), py::arg("quaternions"), py::arg("threads"),
           py::arg("progress"));

  m.def("_prepare_path", &prepare_path, py::arg("path"), py::arg("settings"), py::arg("progress"));
  m.def("_prepare_mesh", &prepare_mesh, py::arg("mesh"), py::arg("settings"), py::arg("name"),
        py::arg("progress"));

  // --- Plan
  py::class_<PyPlan, std::shared_ptr<PyPlan>>(
      m, "Plan",
      "The result of sightline.plan(): candidates, evaluation, selection and tour (or the cell "
      "plan). Arrays of candidates are small copies; `visibility` views the C++ matrix.",
      py::dynamic_attr())
      .def_property_readonly(
          "part", [](const PyPlan& p) { return p.part; }, "The planned Part.")
      .def_property_readonly(
          "positions",
          [](const PyPlan& p) {
            const auto& v = p.plan.views.candidates.views;
            py::array_t<double> a({py::ssize_t(v.size()), py::ssize_t(3)});
            auto r = a.mutable_unchecked<2>();
            for (std::size_t j = 0; j < v.size(); ++j)
              for (int k = 0; k < 3; ++k) r(py::ssize_t(j), k) = v[j].position[k];
            return a;
          },
          "(N, 3) candidate viewpoint positions (metres, part frame).")
      .def_property_readonly(
          "quaternions",
          [](const PyPlan& p) {
            const auto& v = p.plan.views.candidates.views;
            py::array_t<double> a({py::ssize_t(v.size()), py::ssize_t(4)});
            auto r = a.mutable_unchecked<2>();
            for (std::size_t j = 0; j < v.size(); ++j) {
              const Quat& q = v[j].orientation;
              r(py::ssize_t(j), 0) = q.x();
              r(py::ssize_t(j), 1) = q.y();
              r(py::ssize_t(j), 2) = q.z();
              r(py::ssize_t(j), 3) = q.w();
            }
            return a;
          },
          "(N, 4) candidate orientations as quaternions (x, y, z, w), as in plan.json.")
      .def_property_readonly(
          "visible_counts",
          [](const PyPlan& p) {
            const auto& a = p.plan.views.candidates.visibility;
            py::array_t<std::int64_t> out(py::ssize_t(a.num_views()));
            auto r = out.mutable_unchecked<1>();
            for (std::size_t j = 0; j < a.num_views(); ++j)
              r(py::ssize_t(j)) = std::int64_t(a.column(j).size());
            return out;
          },
          "(N,) points measured by each candidate.")
      .def_property_readonly(
          "visibility",
          [](py::object self) {
            return csc_matrix(self.cast<const PyPlan&>().plan.views.candidates.visibility, self);
          },
          "Points x candidates scipy.sparse.csc_matrix (bool); its indices view the C++ array.")
      .def_property_readonly(
          "coverage_curve", [](const PyPlan& p) { return p.plan.views.evaluation.curve; },
          "Greedy coverage C_1..C_k (k = eval_views).")
      .def_property_readonly(
          "auc", [](const PyPlan& p) { return p.plan.views.evaluation.auc; },
          "Mean of the coverage curve.")
      .def_property_readonly(
          "c2", [](const PyPlan& p) { return p.plan.views.evaluation.c2; }, "C_2.")
      .def_property_readonly(
          "c4", [](const PyPlan& p) { return p.plan.views.evaluation.c4; }, "C_4.")
      .def_property_readonly(
          "c6", [](const PyPlan& p) { return p.plan.views.evaluation.c6; }, "C_6.")
      .def_property_readonly(
          "greedy", [](const PyPlan& p) { return p.plan.views.greedy.views; },
          "Candidate indices of the greedy evaluation sequence.")
      .def_property_readonly(
          "selected", [](const PyPlan& p) { return selected_views(p); },
          "Candidate indices of the selected views, in tour order ([] with coverage=0).")
      .def_property_readonly(
          "tour_seconds",
          [](const PyPlan& p) -> py::object {
            if (p.plan.cell_plan) return py::float_(p.plan.cell_plan->tour.tour.cost);
            if (p.plan.selection) return py::float_(p.plan.selection->tour.tour.cost);
            return py::none();
          },
          "Tour cost (s): task-space without a cell, robot time with one; None without "
          "selection.")
      .def_property_readonly(
          "cycle_time",
          [](const PyPlan& p) -> py::object {
            if (!p.plan.cell_plan) return py::none();
            return py::float_(p.plan.cell_plan->cycle.total_seconds);
          },
          "Cycle time (s) with a cell, else None.")
      .def_property_readonly(
          "configurations",
          [](const PyPlan& p) -> py::object {
            if (!p.plan.cell_plan) return py::none();
            return py::cast(p.plan.cell_plan->configurations);
          },
          "With a cell: the chosen configuration (all axes, rad) per selected view; else None.")
      .def_property_readonly(
          "paths",
          [](const PyPlan& p) -> py::object {
            if (!p.plan.cell_plan) return py::none();
            py::list legs;
            for (const CellLeg& l : p.plan.cell_plan->legs) legs.append(py::cast(l.path.waypoints));
            return legs;
          },
          "With a cell: per leg (home -> v1 -> ... -> home) its joint waypoints; else None.")
      .def_property_readonly(
          "seconds", [](const PyPlan& p) { return p.plan.seconds; },
          "Wall time of the library's plan_part.")
      .def_property_readonly(
          "has_cell", [](const PyPlan& p) { return p.plan.cell_plan.has_value(); },
          "Whether the plan was made in a robot cell.")
      .def(
          "document",
          [](const PyPlan& p) {
            py::gil_scoped_release release;
            return plan_document(*p.part, p.plan);
          },
          "The plan document (docs/plan-format.md) as JSON text, as save() writes it (without "
          "the cell.programs list).")
      .def(
          "save",
          [](const PyPlan& p, const std::string& path) {
            py::gil_scoped_release release;
            return write_plan(path, *p.part, p.plan);
          },
          py::arg("path"),
          "Writes plan.json (the CLI's format) atomically and, with a cell whose every leg is "
          "valid, the robot programs beside it; returns the program files.")
      .def(
          "write_programs",
          [](const PyPlan& p, const std::string& dir, const std::string& stem) {
            if (!p.plan.cell_plan) throw py::value_error("the plan has no cell: no robot programs");
            if (p.plan.cell_plan->failed_legs > 0)
              throw py::value_error(std::to_string(p.plan.cell_plan->failed_legs) +
                                    " path legs failed: no robot programs");
            py::gil_scoped_release release;
            std::vector<std::string> files;
            for (const auto& f : io::write_rapid_modules(dir, p.plan.programs))
              files.push_back(f.string());
            const std::filesystem::path csv =
                std::filesystem::path(dir) / (stem + "_trajectory.csv");
            io::write_trajectory_csv(csv, p.plan.programs);
            files.push_back(csv.string());
            return files;
          },
          py::arg("dir"), py::arg("stem") = "plan",
          "Writes the robot programs (RAPID modules and STEM_trajectory.csv) into `dir`; returns "
          "the files. ValueError without a cell or when a leg failed.")
      .def("_indices_address",
           [](const PyPlan& p) {
             return reinterpret_cast<std::uintptr_t>(
                 p.plan.views.candidates.visibility.row_indices().data());
           })
      .def("__repr__", [](const PyPlan& p) {
        return "<sightline.Plan " + p.part->name() + ": " +
               std::to_string(p.plan.views.candidates.views.size()) + " candidates, " +
               std::to_string(selected_views(p).size()) + " selected>";
      });

  m.def("_plan", &plan, py::arg("part"), py::arg("settings"), py::arg("progress"),
        py::arg("output"));

  // The viewer and the picture of a saved plan (the library's viewer stage, as `sightline view`
  // and `sightline render` run it). Each returns a dict of figures.
  m.def(
      "_view",
      [](const std::string& plan_json, const std::string& output, const py::object& progress) {
        const auto figures = run_blocking(progress, [&](const RunControl& control) {
          const viewer::PlanFile plan = viewer::read_plan(plan_json);
          const viewer::PlanCoverage cov = viewer::compute_coverage(plan, control);
          viewer::write_viewer(output, cov);
          return std::array<double, 3>{cov.coverage, cov.never_fraction, cov.never_area};
        });
        py::dict d;
        d["coverage"] = figures[0];
        d["never_measurable_fraction"] = figures[1];
        d["never_measurable_area_m2"] = figures[2];
        return d;
      },
      py::arg("plan_json"), py::arg("output"), py::arg("progress"));
  m.def(
      "_render",
      [](const std::string& plan_json, const std::string& output, int width, int height,
         const std::string& camera, int threads, const py::object& progress) {
        viewer::RenderOptions ro;
        ro.width = width;
        ro.height = height;
        ro.camera = camera;
        ro.threads = threads;
        if (auto why = ro.validate(); !why.empty()) throw Error(why);
        run_blocking(progress, [&](const RunControl& control) {
          const viewer::PlanFile plan = viewer::read_plan(plan_json);
          const viewer::PlanCoverage cov = viewer::compute_coverage(plan, control);
          viewer::write_png(output, viewer::render_plan(cov, ro));
          return 0;
        });
      },
      py::arg("plan_json"), py::arg("output"), py::arg("width"), py::arg("height"),
      py::arg("camera"), py::arg("threads"), py::arg("progress"));
}
