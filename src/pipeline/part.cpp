#include "sightline/pipeline/part.hpp"

#include <fmt/core.h>

#include <cmath>

#include <algorithm>

#include "sightline/cad/cad.hpp"
#include "sightline/core/units.hpp"
#include "sightline/raycast/ray_caster.hpp"

namespace sightline {

namespace {

std::string mm(double metres) {
  return fmt::format("{:.4g} mm", metres * 1e3);
}
std::string deg(double radians) {
  return fmt::format("{:.4g} deg", rad2deg(radians));
}

}  // namespace

std::string PartSettings::validate() const {
  if (units != InputUnits::kMillimetre && units != InputUnits::kMetre)
    return "--units must be mm or m";
  if (!std::isfinite(fit_length) || fit_length < 0)
    return "--fit must be a length >= 0 (0 keeps the size), got " + mm(fit_length);
  if (sensor.empty()) return "--sensor must name a preset or a sensor YAML file";
  if (!std::isfinite(delta_max) || !(delta_max > 0))
    return "--delta must be a length > 0, got " + mm(delta_max);
  if (!std::isfinite(theta_max) || !(theta_max > 0) || !(theta_max < deg2rad(90)))
    return "--theta-max must be an angle in (0, 90) deg, got " + deg(theta_max);
  if (!std::isfinite(oversampling) || !(oversampling >= 1))
    return fmt::format("oversampling must be >= 1, got {:.4g}", oversampling);
  if (threads < 0) return "--threads must be >= 0 (0 = all cores)";
  if (max_points == 0) return "max_points must be >= 1";
  if (!std::isfinite(chordal) || chordal < 0)
    return "--chordal must be a length >= 0 (0 = delta / 10), got " + mm(chordal);
  if (!std::isfinite(angular) || !(angular > 0) || !(angular <= deg2rad(90)))
    return "--angular must be an angle in (0, 90] deg, got " + deg(angular);
  return {};
}

// Destruction runs in reverse order: the scene before the caster it points to, the caster before
// the mesh it was built from.
struct Part::Impl {
  PartSettings settings;
  std::string name;
  MeshLoadResult loaded;
  ScannerModel scanner;
  MeasurementSpec spec;
  SamplingResult sampling;
  CadInput cad;
  std::vector<PartFace> faces;
  std::vector<std::uint32_t> point_faces;
  std::unique_ptr<RayCaster> caster;
  std::unique_ptr<SimulationScene> scene;
  std::vector<std::string> warnings;
};

Part::Part(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Part::Part(Part&&) noexcept = default;
Part& Part::operator=(Part&&) noexcept = default;
Part::~Part() = default;

namespace {

// The sensor and the spec, checked before the mesh is read.
void load_sensor(Part::Impl& impl) {
  const PartSettings& s = impl.settings;
  if (auto why = s.validate(); !why.empty()) throw Error(why);
  impl.scanner = scanner_by_name_or_file(s.sensor);
  impl.spec.delta_max = s.delta_max;
  impl.spec.theta_max = s.theta_max;
  if (auto why = impl.spec.validate(); !why.empty()) throw Error(why);
  if (s.delta_max < impl.scanner.delta_min) {
    throw Error(fmt::format("--delta {} is finer than the {} the sensor '{}' resolves",
                            mm(s.delta_max), mm(impl.scanner.delta_min), impl.scanner.name));
  }
}

MeshLoadOptions mesh_options(const PartSettings& s) {
  MeshLoadOptions o;
  o.units = s.units;
  o.fit_length = s.fit_length;
  o.orient = s.orient;
  return o;
}

// Per face of the cleaned mesh: its triangles and their area. `count` faces (ids 0..count-1).
std::vector<PartFace> faces_of(const TriangleMesh& mesh, std::size_t count) {
  std::vector<PartFace> faces(count);
  for (std::size_t i = 0; i < count; ++i) faces[i].id = static_cast<std::uint32_t>(i);
  for (std::size_t t = 0; t < mesh.face_ids.size(); ++t) {
    const std::uint32_t f = mesh.face_ids[t];
    if (f >= count) continue;
    ++faces[f].triangles;
    faces[f].mesh_area += mesh.triangle_area(t);
  }
  for (PartFace& f : faces) f.area = f.mesh_area;
  return faces;
}

// The faces an in-memory mesh's face ids name (0 to the largest id).
std::size_t face_count(const TriangleMesh& mesh) {
  std::size_t n = 0;
  for (const std::uint32_t f : mesh.face_ids)
    if (f != kNoFace) n = std::max<std::size_t>(n, std::size_t{f} + 1);
  return n;
}

// --faces against the part's faces, before sampling.
void check_target_faces(const Part::Impl& impl) {
  const std::vector<std::uint32_t>& wanted = impl.settings.faces;
  if (wanted.empty()) return;
  if (impl.faces.empty()) {
    throw Error(with_file(impl.name,
                          "--faces needs a part with faces (a STEP or IGES file); "
                          "this mesh has none"));
  }
  for (const std::uint32_t f : wanted) {
    if (f >= impl.faces.size()) {
      throw Error(with_file(impl.name, fmt::format("--faces: the part has no face {} (its faces "
                                                   "are 0 to {}; sightline inspect lists them)",
                                                   f, impl.faces.size() - 1)));
    }
    if (impl.faces[f].triangles == 0) {
      throw Error(with_file(impl.name, fmt::format("--faces: face {} has no triangles (it could "
                                                   "not be tessellated)",
                                                   f)));
    }
  }
}

}  // namespace

PartMesh read_part_mesh(const std::filesystem::path& file, const PartSettings& settings,
                        const CancelToken* cancel) {
  if (auto why = settings.validate(); !why.empty()) throw Error(why);
  PartMesh out;
  if (!cad::is_cad_file(file)) {
    out.loaded = load_mesh(file, mesh_options(settings));
    out.faces = faces_of(out.loaded.mesh, face_count(out.loaded.mesh));
    return out;
  }
  cad::TessellationOptions to;
  to.chordal = settings.chordal_deviation();
  to.angular = settings.angular;
  to.fit_length = settings.fit_length;
  const cad::CadMesh cm = cad::read_cad(file, to, cancel);
  // Coordinates are in metres already (units from the file); B-rep faces are oriented, but sewn
  // shells may face inward as a whole: orienting fixes that and changes nothing on a solid.
  MeshLoadOptions mo = mesh_options(settings);
  mo.units = InputUnits::kMetre;
  mo.orient = true;
  out.loaded = load_mesh(cm.mesh, mo, file.string());
  out.loaded.stats.format = cm.stats.format;
  out.loaded.stats.reader = "opencascade";
  CadInput& c = out.cad;
  c.format = cm.stats.format;
  c.file_unit = cm.stats.file_unit;
  c.solids = cm.stats.solids;
  c.shells = cm.stats.shells;
  c.open_shells = cm.stats.open_shells;
  c.loose_faces = cm.stats.loose_faces;
  c.sewn_faces = cm.stats.sewn_faces;
  c.dropped_faces = cm.stats.dropped_faces;
  c.chordal = to.chordal;
  c.angular = to.angular;
  c.read_seconds = cm.stats.read_seconds;
  c.tessellation_seconds = cm.stats.tessellation_seconds;
  c.warnings = cm.warnings;
  out.faces = faces_of(out.loaded.mesh, cm.faces.size());
  const double s2 = out.loaded.stats.scale_applied * out.loaded.stats.scale_applied;
  for (std::size_t i = 0; i < cm.faces.size(); ++i) {
    out.faces[i].surface = cm.faces[i].surface;
    out.faces[i].area = cm.faces[i].area * s2;
    out.faces[i].solid = cm.faces[i].solid;
  }
  return out;
}

namespace {

// The surface points' faces; with --faces, only the target faces' points are kept.
void restrict_to_faces(Part::Impl& impl) {
  const TriangleMesh& mesh = impl.loaded.mesh;
  if (!mesh.has_faces()) return;
  SurfacePoints& pts = impl.sampling.points;
  impl.point_faces.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::uint32_t f = mesh.face_ids[pts.triangles[i]];
    impl.point_faces[i] = f;
    if (f < impl.faces.size()) ++impl.faces[f].points;
  }
  const std::vector<std::uint32_t>& wanted = impl.settings.faces;
  if (wanted.empty()) return;
  for (PartFace& f : impl.faces)
    f.target = std::find(wanted.begin(), wanted.end(), f.id) != wanted.end();
  SurfacePoints kept;
  std::vector<std::uint32_t> kept_faces;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::uint32_t f = impl.point_faces[i];
    if (f >= impl.faces.size() || !impl.faces[f].target) continue;
    kept.positions.push_back(pts.positions[i]);
    kept.normals.push_back(pts.normals[i]);
    kept.triangles.push_back(pts.triangles[i]);
    kept_faces.push_back(f);
  }
  if (kept.size() == 0) {
    throw Error(with_file(impl.name, fmt::format("--faces: the chosen faces hold no surface point "
                                                 "at --delta {}",
                                                 mm(impl.settings.delta_max))));
  }
  pts = std::move(kept);
  impl.point_faces = std::move(kept_faces);
}

}  // namespace

// Sampling, caster and scene of a loaded mesh.
Part Part::finish(std::unique_ptr<Part::Impl> impl, const RunControl& control) {
  throw_if_cancelled(control.cancel);
  const PartSettings& s = impl->settings;
  const MeshStatistics& st = impl->loaded.stats;
  control.say(fmt::format("loaded {} ({} triangles, area {:.6g} mm^2)", impl->name,
                          impl->loaded.mesh.num_triangles(), st.area * 1e6));
  const auto warn = [&](const std::string& problem) {
    impl->warnings.push_back(with_file(impl->name, problem));
    control.warn(impl->warnings.back());
  };
  for (const std::string& w : mesh_warnings(st, s.orient)) warn(w);
  const Vec3 size = st.bounds.size();
  if (!std::isfinite(st.area) || !size.allFinite()) {
    throw Error(
        with_file(impl->name, fmt::format("the part is too large to measure ({:.3g} m across, "
                                          "area {:.3g} m^2): check --units and --fit",
                                          size.maxCoeff(), st.area)));
  }
  if (size.maxCoeff() < s.delta_max) {
    throw Error(with_file(impl->name,
                          fmt::format("the part's largest extent ({}) is below --delta ({}): there "
                                      "is no surface to measure at that spacing (is it in metres? "
                                      "--units m; or use --fit, or a finer --delta)",
                                      mm(size.maxCoeff()), mm(s.delta_max))));
  }
  const double wanted = st.area / (s.delta_max * s.delta_max);
  if (wanted < 100.0) {
    warn(
        fmt::format("only about {:.0f} surface points at --delta {}: the part is {} across; is it "
                    "in metres (--units m) or does it need --fit?",
                    wanted, mm(s.delta_max), mm(size.maxCoeff())));
  }
  if (!(wanted <= static_cast<double>(s.max_points))) {
    throw Error(with_file(
        impl->name,
        fmt::format("{:.3g} surface points at --delta {} over {:.6g} mm^2 exceed the limit of {} "
                    "(check --units and --fit, or use a coarser --delta)",
                    wanted, mm(s.delta_max), st.area * 1e6, s.max_points)));
  }
  check_target_faces(*impl);
  for (const std::string& w : impl->cad.warnings) warn(w);
  SamplingOptions so;
  so.delta_max = s.delta_max;
  so.oversampling = s.oversampling;
  so.seed = s.seed;
  so.threads = s.threads;
  so.cancel = control.cancel;
  if (auto why = so.validate(); !why.empty()) throw Error(with_file(impl->name, why));
  try {
    impl->sampling = sample_surface(impl->loaded.mesh, so);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    throw Error(with_file(impl->name, e.what()));
  }
  control.say(fmt::format("sampled {} surface points at {} from {} Monte Carlo samples ({:.3f} s)",
                          impl->sampling.points.size(), mm(s.delta_max),
                          impl->sampling.monte_carlo_samples, impl->sampling.seconds));
  restrict_to_faces(*impl);
  if (!s.faces.empty())
    control.say(fmt::format("planning for {} points on {} target faces (the other faces occlude)",
                            impl->sampling.points.size(), s.faces.size()));
  throw_if_cancelled(control.cancel);
  impl->caster = make_embree_caster(impl->loaded.mesh);
  impl->scene = std::make_unique<SimulationScene>(impl->sampling.points, *impl->caster);
  impl->sampling.points = SurfacePoints{};  // the scene holds its own copy
  return Part(std::move(impl));
}

namespace {

// Out of memory is a one-line error naming the part, with the likely cause.
template <typename F>
Part guarded(const std::string& name, const PartSettings& s, F&& prepare) {
  try {
    return prepare();
  } catch (const std::bad_alloc&) {
    throw Error(with_file(name, fmt::format("out of memory preparing the part at --delta {} (check "
                                            "--fit and --units, or use a coarser --delta)",
                                            mm(s.delta_max))));
  }
}

}  // namespace

Part Part::load(const std::filesystem::path& mesh, const PartSettings& settings,
                const RunControl& control) {
  return guarded(mesh.string(), settings, [&] {
    auto impl = std::make_unique<Impl>();
    impl->settings = settings;
    impl->name = mesh.string();
    load_sensor(*impl);
    PartMesh read = read_part_mesh(mesh, settings, control.cancel);
    impl->loaded = std::move(read.loaded);
    impl->cad = std::move(read.cad);
    impl->faces = std::move(read.faces);
    return finish(std::move(impl), control);
  });
}

Part Part::from_mesh(const TriangleMesh& mesh, const PartSettings& settings,
                     const std::string& name, const RunControl& control) {
  return guarded(name, settings, [&] {
    auto impl = std::make_unique<Impl>();
    impl->settings = settings;
    impl->name = name;
    load_sensor(*impl);
    impl->loaded = load_mesh(mesh, mesh_options(settings), name);
    impl->faces = faces_of(impl->loaded.mesh, face_count(impl->loaded.mesh));
    return finish(std::move(impl), control);
  });
}

const std::string& Part::name() const {
  return impl_->name;
}
const std::vector<std::string>& Part::warnings() const {
  return impl_->warnings;
}
const TriangleMesh& Part::mesh() const {
  return impl_->loaded.mesh;
}
const MeshStatistics& Part::mesh_stats() const {
  return impl_->loaded.stats;
}
const SurfacePoints& Part::points() const {
  return impl_->scene->points();
}
const SamplingResult& Part::sampling() const {
  return impl_->sampling;
}
const ScannerModel& Part::scanner() const {
  return impl_->scanner;
}
const MeasurementSpec& Part::spec() const {
  return impl_->spec;
}
const SimulationScene& Part::scene() const {
  return *impl_->scene;
}
const PartSettings& Part::settings() const {
  return impl_->settings;
}
const std::vector<PartFace>& Part::faces() const {
  return impl_->faces;
}
const std::vector<std::uint32_t>& Part::point_faces() const {
  return impl_->point_faces;
}
const CadInput& Part::cad() const {
  return impl_->cad;
}

Part Part::subset(std::span<const std::uint8_t> keep) const {
  const SurfacePoints& all = points();
  if (keep.size() != all.size())
    throw Error(with_file(impl_->name, fmt::format("a subset of {} flags for {} surface points",
                                                   keep.size(), all.size())));
  auto impl = std::make_unique<Impl>();
  impl->settings = impl_->settings;
  impl->name = impl_->name;
  impl->loaded = impl_->loaded;
  impl->scanner = impl_->scanner;
  impl->spec = impl_->spec;
  impl->sampling = impl_->sampling;
  SurfacePoints sp;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    sp.positions.push_back(all.positions[i]);
    sp.normals.push_back(all.normals[i]);
    sp.triangles.push_back(all.triangles[i]);
  }
  impl->caster = make_embree_caster(impl->loaded.mesh);
  impl->scene = std::make_unique<SimulationScene>(sp, *impl->caster);
  return Part(std::move(impl));
}

SimulationResult Part::simulate(std::span<const Pose> views, int threads) const {
  SimulationOptions so;
  so.spec = impl_->spec;
  so.threads = threads;
  return simulate_views(*impl_->scene, impl_->scanner, views, so);
}

}  // namespace sightline
