#include "sightline/pipeline/part.hpp"

#include <fmt/core.h>

#include <cmath>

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
  std::unique_ptr<RayCaster> caster;
  std::unique_ptr<SimulationScene> scene;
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

}  // namespace

// Sampling, caster and scene of a loaded mesh.
Part Part::finish(std::unique_ptr<Part::Impl> impl, const RunControl& control) {
  throw_if_cancelled(control.cancel);
  const PartSettings& s = impl->settings;
  const MeshStatistics& st = impl->loaded.stats;
  control.say(fmt::format("loaded {} ({} triangles, area {:.6g} mm^2)", impl->name,
                          impl->loaded.mesh.num_triangles(), st.area * 1e6));
  const double wanted = st.area / (s.delta_max * s.delta_max);
  if (!(wanted <= static_cast<double>(s.max_points))) {
    throw Error(with_file(
        impl->name,
        fmt::format("{:.3g} surface points at --delta {} over {:.6g} mm^2 exceed the limit of {} "
                    "(check --units and --fit, or use a coarser --delta)",
                    wanted, mm(s.delta_max), st.area * 1e6, s.max_points)));
  }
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
    impl->loaded = load_mesh(mesh, mesh_options(settings));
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
    return finish(std::move(impl), control);
  });
}

const std::string& Part::name() const {
  return impl_->name;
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
