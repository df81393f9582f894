// Reading plan.json back and recomputing its coverage. nlohmann-json stays inside the viewer
// stage's translation units.
#include "sightline/viewer/plan_file.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sightline/core/error.hpp"

namespace sightline::viewer {

using json = nlohmann::json;

namespace {

Pose pose_of(const json& v, const std::string& what) {
  const json& p = v.at("position");
  const json& q = v.at("orientation");
  if (!p.is_array() || p.size() != 3 || !q.is_array() || q.size() != 4)
    throw Error(what + " has no position [x, y, z] and orientation [qx, qy, qz, qw]");
  Pose pose;
  pose.position = Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  Quat quat(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
  const double n = quat.norm();
  if (!pose.position.allFinite() || !std::isfinite(n) || n < 0.9 || n > 1.1)
    throw Error(what + " has a non-finite position or a non-unit quaternion");
  pose.orientation = quat.normalized();
  return pose;
}

Vec3 vec3_of(const json& a) {
  return Vec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
}

// The part's settings: input.settings when recorded, else what older documents say.
PartSettings settings_of(const json& doc) {
  PartSettings s;
  const json& input = doc.at("input");
  if (input.contains("settings")) {
    const json& st = input.at("settings");
    s.units =
        st.at("units").get<std::string>() == "m" ? InputUnits::kMetre : InputUnits::kMillimetre;
    s.fit_length = st.at("fit_m").get<double>();
    s.orient = st.at("orient").get<bool>();
    s.sensor = st.at("sensor").get<std::string>();
    s.delta_max = st.at("delta_max_m").get<double>();
    s.theta_max = st.at("theta_max_rad").get<double>();
    s.oversampling = st.value("oversampling", s.oversampling);
    s.seed = st.at("seed").get<std::uint64_t>();
    s.chordal = st.value("chordal_m", s.chordal);  // CAD tessellation (docs/cad.md)
    s.angular = st.value("angular_rad", s.angular);
    s.faces = st.value("faces", s.faces);
    return s;
  }
  // Documents before input.settings: the scale tells mm, m or a fit to the longest side.
  const json& params = doc.at("parameters");
  s.delta_max = params.at("delta_max_m").get<double>();
  s.theta_max = params.at("theta_max_deg").get<double>() * 3.14159265358979323846 / 180.0;
  s.seed = params.at("seed").get<std::uint64_t>();
  s.sensor = doc.at("sensor").at("name").get<std::string>();
  const json& ms = input.at("mesh_stats");
  const double scale = ms.at("scale_applied").get<double>();
  if (std::abs(scale - 1e-3) < 1e-15) {
    s.units = InputUnits::kMillimetre;
  } else if (std::abs(scale - 1.0) < 1e-12) {
    s.units = InputUnits::kMetre;
  } else {
    s.fit_length = (vec3_of(ms.at("bbox_max_m")) - vec3_of(ms.at("bbox_min_m"))).maxCoeff();
  }
  s.orient = ms.value("flipped_triangles", 0) > 0;
  return s;
}

std::filesystem::path resolve_mesh(const std::filesystem::path& plan, const std::string& mesh) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path as_written(mesh);
  if (fs::is_regular_file(as_written, ec)) return as_written;
  if (as_written.is_relative()) {
    const fs::path beside = plan.parent_path() / as_written.filename();
    if (fs::is_regular_file(beside, ec)) return beside;
  }
  throw Error(with_file(plan.string(),
                        "the mesh it names, " + mesh + ", does not exist (nor beside the plan)"));
}

// Read-only look-ups for the figures, which older or edited documents may lack: a missing key (or a
// non-object) gives null, or the default. (nlohmann's const operator[] on a missing key is
// undefined behaviour: fuzzing found it reading freed memory.)
const json& member(const json& o, const char* key) {
  static const json kNull;
  if (!o.is_object()) return kNull;
  const auto it = o.find(key);
  return it == o.end() ? kNull : *it;
}
template <class T>
json value_or(const json& o, const char* key, T fallback) {
  const json& v = member(o, key);
  return v.is_null() ? json(fallback) : v;
}

std::string figures_of(const json& doc) {
  json f;
  const json& input = member(doc, "input");
  f["mesh"] = member(input, "mesh");
  f["points"] = member(input, "points");
  f["sensor"] = member(member(doc, "sensor"), "name");
  if (input.contains("faces")) f["faces"] = input.at("faces");  // per CAD face
  f["parameters"] = member(doc, "parameters");
  if (doc.contains("evaluation")) f["evaluation"] = doc.at("evaluation");
  if (doc.contains("statistics"))
    f["viewpoints_simulated"] = value_or(member(doc, "statistics"), "viewpoints_simulated", 0);
  const json* sel = nullptr;
  if (doc.contains("cell")) {
    const json& c = doc.at("cell");
    sel = &member(c, "selected");
    f["cell"] = {{"name", member(c, "name")},
                 {"controller", value_or(c, "controller", "")},
                 {"axes", value_or(c, "axes", json::array())},
                 {"cycle_time", value_or(c, "cycle_time", json::object())},
                 {"tour_seconds", value_or(member(c, "tour"), "seconds", 0.0)},
                 {"failed_legs", value_or(member(c, "paths"), "failed", 0)}};
  } else if (doc.contains("selected")) {
    sel = &doc.at("selected");
    if (doc.contains("tour")) f["tour_seconds"] = value_or(doc.at("tour"), "seconds", 0.0);
  }
  if (sel != nullptr) {
    f["selected"] = {{"count", value_or(*sel, "count", 0)},
                     {"coverage", value_or(*sel, "coverage", 0.0)},
                     {"target", member(*sel, "target")},
                     {"optimal", value_or(*sel, "optimal", false)},
                     {"lower_bound", value_or(*sel, "lower_bound", 0)},
                     {"stop", value_or(*sel, "stop", "")}};
  }
  return f.dump();
}

}  // namespace

PlanFile read_plan(const std::filesystem::path& plan_json) {
  const std::string name = plan_json.string();
  std::ifstream in(plan_json, std::ios::binary);
  if (!in) throw Error(with_file(name, "cannot open the plan file"));
  std::stringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::exception& e) {
    std::string why = e.what();
    if (const auto p = why.find("] "); p != std::string::npos) why = why.substr(p + 2);
    throw Error(with_file(name, "not valid JSON (" + why + ")"));
  }
  if (!doc.is_object() || doc.value("format", std::string()) != "sightline-plan")
    throw Error(with_file(name, "not a sightline plan (no \"format\": \"sightline-plan\")"));
  if (doc.value("format_version", 0) != 1)
    throw Error(with_file(name, "unsupported plan format_version (this reader knows 1)"));
  PlanFile plan;
  plan.path = plan_json;
  try {
    const json& input = doc.at("input");
    plan.settings = settings_of(doc);
    const json& ms = input.at("mesh_stats");
    plan.expected.triangles = ms.at("triangles").get<std::size_t>();
    plan.expected.area = ms.at("area_m2").get<double>();
    plan.expected.bounds.extend(vec3_of(ms.at("bbox_min_m")));
    plan.expected.bounds.extend(vec3_of(ms.at("bbox_max_m")));
    plan.points = input.at("points").get<std::size_t>();
    if (!doc.contains("viewpoints"))
      throw Error("has no viewpoints (written by plan --json? use plan -o)");
    for (const json& v : doc.at("viewpoints"))
      plan.candidates.push_back(pose_of(v, fmt::format("viewpoint {}", plan.candidates.size())));
    const json* views = nullptr;
    if (doc.contains("cell")) {
      const json& c = doc.at("cell");
      plan.cell = c.at("name").get<std::string>();
      plan.cell_source = c.value("source", std::string());
      views = &c.at("selected").at("views");
      for (const json& v : *views)
        plan.configurations.push_back(v.at("configuration").get<std::vector<double>>());
      for (const json& l : c.at("paths").at("legs")) {
        CellLegPath leg;
        leg.from = l.at("from").dump();
        leg.to = l.at("to").dump();
        leg.valid = l.value("valid", false);
        leg.waypoints = l.at("waypoints").get<std::vector<std::vector<double>>>();
        plan.legs.push_back(std::move(leg));
      }
    } else if (doc.contains("selected")) {
      views = &doc.at("selected").at("views");
      if (const json& tour = member(doc, "tour"); tour.contains("home"))
        plan.home = pose_of(tour.at("home"), "tour.home");
    }
    if (views == nullptr || views->empty())
      throw Error("has no selected views (planned with --coverage 0?)");
    for (const json& v : *views) {
      const auto j = v.at("viewpoint").get<std::size_t>();
      if (j >= plan.candidates.size())
        throw Error(fmt::format("selected viewpoint {} is not among the {} viewpoints", j,
                                plan.candidates.size()));
      plan.selected.push_back(j);
    }
    if (plan.selected.size() > 0xfffe) throw Error("too many selected views");
    plan.figures_json = figures_of(doc);
    plan.mesh = resolve_mesh(plan_json, input.at("mesh").get<std::string>());
  } catch (const json::exception& e) {
    std::string why = e.what();
    if (const auto p = why.find("] "); p != std::string::npos) why = why.substr(p + 2);
    throw Error(with_file(name, "not a readable sightline plan (" + why + ")"));
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(name + ":", 0) == 0) throw;
    throw Error(with_file(name, what));
  }
  return plan;
}

std::array<std::uint8_t, 3> check_colour(bool measured) {
  // Teal and magenta: apart from every class colour, so a picture tells which mode it shows.
  return measured ? std::array<std::uint8_t, 3>{0, 137, 123}
                  : std::array<std::uint8_t, 3>{233, 30, 99};
}

std::array<std::uint8_t, 3> class_colour(PointClass c) {
  switch (c) {
    case PointClass::kNever:
      return {123, 44, 191};  // purple: the part's own limit
    case PointClass::kZero:
      return {214, 39, 40};  // red: measurable, not selected
    case PointClass::kOne:
      return {255, 191, 0};  // amber
    case PointClass::kTwo:
      return {139, 195, 74};  // light green
    case PointClass::kThreePlus:
      return {27, 120, 55};  // dark green
  }
  return {128, 128, 128};
}

const char* to_string(PointClass c) {
  switch (c) {
    case PointClass::kNever:
      return "no candidate measures it";
    case PointClass::kZero:
      return "0 views";
    case PointClass::kOne:
      return "1 view";
    case PointClass::kTwo:
      return "2 views";
    case PointClass::kThreePlus:
      return "3+ views";
  }
  return "?";
}

namespace {

bool close(double a, double b, double scale) {
  return std::abs(a - b) <= 1e-6 * scale;
}

void check_mesh(const PlanFile& plan, const Part& part) {
  const MeshStatistics& s = part.mesh_stats();
  const ExpectedMesh& e = plan.expected;
  const std::string who = plan.mesh.string();
  const std::string where = " (plan " + plan.path.string() + ")";
  if (s.triangles != e.triangles)
    throw Error(with_file(who, fmt::format("does not match the plan: {} triangles, the plan was "
                                           "made on {}{}",
                                           s.triangles, e.triangles, where)));
  const double diag = std::max(1e-12, e.bounds.size().norm());
  if (!close(s.area, e.area, std::max(1e-18, e.area)))
    throw Error(with_file(who, fmt::format("does not match the plan: area {:.6g} mm^2, the plan "
                                           "was made on {:.6g} mm^2{}",
                                           s.area * 1e6, e.area * 1e6, where)));
  for (int c = 0; c < 3; ++c) {
    if (!close(s.bounds.min[c], e.bounds.min[c], diag) ||
        !close(s.bounds.max[c], e.bounds.max[c], diag))
      throw Error(with_file(who, "does not match the plan: its bounding box differs" + where));
  }
  if (part.points().size() != plan.points)
    throw Error(with_file(who, fmt::format("does not match the plan: {} surface points, the plan "
                                           "has {}{}",
                                           part.points().size(), plan.points, where)));
}

}  // namespace

PlanCoverage compute_coverage(const PlanFile& plan, const RunControl& control) {
  return compute_coverage(plan, Part::load(plan.mesh, plan.settings, control), control);
}

PlanCoverage compute_coverage(const PlanFile& plan, Part part, const RunControl& control) {
  const auto t0 = std::chrono::steady_clock::now();
  check_mesh(plan, part);
  control.say(fmt::format("simulating the plan's {} candidates again", plan.candidates.size()));
  const SimulationResult sim = part.simulate(plan.candidates, plan.settings.threads);
  const std::size_t m = part.points().size();
  PlanCoverage out{plan, std::move(part)};
  out.counts.assign(m, 0);
  out.measurable.assign(m, 0);
  out.first_view.assign(m, 0xffff);
  for (std::size_t j = 0; j < sim.visibility.num_views(); ++j)
    for (const std::uint32_t i : sim.visibility.column(j)) out.measurable[i] = 1;
  for (std::size_t k = 0; k < plan.selected.size(); ++k) {
    const auto col = sim.visibility.column(plan.selected[k]);
    out.view_points.emplace_back(col.begin(), col.end());
    std::size_t adds = 0;
    for (const std::uint32_t i : col) {
      if (out.counts[i] < 255) ++out.counts[i];
      if (out.first_view[i] == 0xffff) {
        out.first_view[i] = static_cast<std::uint16_t>(k);
        ++adds;
      }
    }
    out.view_adds.push_back(adds);
  }
  out.classes.resize(m);
  std::size_t covered = 0, never = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const int c = out.counts[i];
    covered += c > 0;
    never += out.measurable[i] == 0;
    out.classes[i] = out.measurable[i] == 0 ? PointClass::kNever
                     : c == 0               ? PointClass::kZero
                     : c == 1               ? PointClass::kOne
                     : c == 2               ? PointClass::kTwo
                                            : PointClass::kThreePlus;
  }
  out.coverage = m ? double(covered) / double(m) : 0.0;
  out.never_fraction = m ? double(never) / double(m) : 0.0;
  out.never_area = out.never_fraction * out.part.mesh_stats().area;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sightline::viewer
