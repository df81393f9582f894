#include "commands.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include <fmt/core.h>

#include "sightline/cad/cad.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/points_ply.hpp"
#include "sightline/io/views_json.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/sensor/scanner.hpp"
#include "sightline/viewer/render.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::cli {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet) {}
  template <typename... A>
  void say(fmt::format_string<A...> f, A&&... a) const {
    if (quiet_) return;
    std::fputs(("[sightline] " + fmt::format(f, std::forward<A>(a)...) + "\n").c_str(), stderr);
  }

 private:
  bool quiet_;
};

// An output file's folder must exist before any work starts.
void check_output_folder(const std::string& output) {
  io::check_output_path(output);
}

void print_json(const json& j) {
  std::cout << j.dump(2) << std::endl;
}

}  // namespace

void print_warning(const std::string& message) {
  std::fputs(("sightline: warning: " + message + "\n").c_str(), stderr);
}

RunControl run_control(bool quiet, const CancelToken* cancel) {
  RunControl control;
  control.cancel = cancel;
  if (!quiet) {
    control.progress = [](const std::string& m) {
      std::fputs(("[sightline] " + m + "\n").c_str(), stderr);
    };
  }
  control.warning = print_warning;
  return control;
}

double parse_length_mm(const std::string& text) {
  return parse_length(text);
}

double flag_value(const char* flag, const std::string& text, double (*parse)(const std::string&)) {
  try {
    return parse(text);
  } catch (const Error& e) {
    throw Error(std::string(flag) + " " + e.what());
  }
}

namespace {

// The CAD file's reading and its faces (with coverage when planned), for the text output.
void print_cad_faces(const CadInput& cad, const std::vector<PartFace>& faces,
                     const std::vector<FaceCoverage>& coverage) {
  if (!cad.format.empty()) {
    std::cout << fmt::format(
        "  {} in {}: {} solids, {} shells ({} open), {} faces; tessellated at chordal {:.4g} mm, "
        "angular {:.3g} deg\n",
        cad.format == "step" ? "STEP" : "IGES", cad.file_unit.empty() ? "?" : cad.file_unit,
        cad.solids, cad.shells, cad.open_shells, faces.size(), cad.chordal * 1e3,
        rad2deg(cad.angular));
    for (const std::string& w : cad.warnings) std::cout << "  warning: " << w << "\n";
  }
  for (const PartFace& f : faces) {
    std::string line = fmt::format("  face {:>3} {:<10} {:>12.6g} mm^2, {:>6} triangles", f.id,
                                   f.surface.empty() ? "-" : f.surface, f.area * 1e6, f.triangles);
    if (f.id < coverage.size()) {
      const FaceCoverage& c = coverage[f.id];
      line += f.target && c.points
                  ? fmt::format(", {:>6} points, {:6.2f} % covered", c.points, 100 * c.coverage())
                  : fmt::format(", {:>6} points, not a target", f.points);
    }
    std::cout << line << "\n";
  }
}

}  // namespace

PartSettings part_settings_of(const CommonOptions& c) {
  PartSettings s;
  s.units = c.units == "m" ? InputUnits::kMetre : InputUnits::kMillimetre;
  s.fit_length = c.fit.empty() ? 0.0 : flag_value("--fit", c.fit, parse_length_mm);
  s.orient = c.orient;
  s.sensor = c.sensor;
  s.delta_max = flag_value("--delta", c.delta, parse_length_mm);
  s.theta_max = flag_value("--theta-max", c.theta_max, parse_angle);
  s.seed = c.seed;
  s.threads = c.threads;
  s.chordal = c.chordal.empty() ? 0.0 : flag_value("--chordal", c.chordal, parse_length_mm);
  s.angular = flag_value("--angular", c.angular, parse_angle);
  s.faces = c.faces;
  if (auto why = s.validate(); !why.empty()) throw Error(why);
  return s;
}

namespace {

// `inspect plan.json`: the per-face area, points and coverage a plan recorded (docs/cad.md).
int inspect_plan(const CommonOptions& common, const std::string& plan_path) {
  json doc;
  try {
    std::ifstream in(plan_path);
    if (!in) throw Error("cannot open the file for reading");
    doc = json::parse(in);
    if (doc.value("format", "") != "sightline-plan") throw Error("not a sightline plan");
  } catch (const json::exception&) {
    throw Error(with_file(plan_path, "not a JSON plan document"));
  } catch (const Error& e) {
    throw Error(with_file(plan_path, e.what()));
  }
  const json& input = doc["input"];
  if (!input.contains("faces"))
    throw Error(with_file(plan_path, "the plan's part has no faces (not a CAD part)"));
  if (common.json) {
    print_json(json{{"file", plan_path},
                    {"mesh", input["mesh"]},
                    {"faces", input["faces"]},
                    {"cad", input.value("cad", json::object())}});
    return 0;
  }
  std::cout << fmt::format("{}: plan of {}, {} faces\n", plan_path,
                           input["mesh"].get<std::string>(), input["faces"].size());
  for (const json& f : input["faces"]) {
    const json& c = f["coverage"];
    std::cout << fmt::format("  face {:>3} {:<10} {:>12.6g} mm^2, {:>6} points, {}\n",
                             f["id"].get<int>(), f["surface"].get<std::string>(),
                             f["area_m2"].get<double>() * 1e6, f["points"].get<std::size_t>(),
                             c.is_null() ? std::string("not a target")
                                         : fmt::format("{:6.2f} % covered", 100 * c.get<double>()));
  }
  return 0;
}

}  // namespace

int run_inspect(const CommonOptions& common, const std::string& mesh_path) {
  if (std::filesystem::path(mesh_path).extension() == ".json")
    return inspect_plan(common, mesh_path);
  const auto t0 = Clock::now();
  const PartSettings ps = part_settings_of(common);
  const PartMesh part_mesh = read_part_mesh(mesh_path, ps);
  const MeshStatistics& s = part_mesh.loaded.stats;
  const std::vector<std::string> warnings = mesh_warnings(s, ps.orient);
  for (const std::string& w : warnings) print_warning(with_file(mesh_path, w));
  json j = json::parse(part_mesh_document(part_mesh));
  j["file"] = mesh_path;
  j["warnings"] = warnings;
  j["seconds"] = since(t0);
  if (common.json) {
    print_json(j);
  } else {
    const Vec3 size = s.bounds.size() * 1e3;
    std::cout << fmt::format(
        "{}: {} vertices, {} triangles ({} read, {} degenerate and {} duplicate dropped)\n"
        "  area {:.6g} mm^2, bounding box {:.4g} x {:.4g} x {:.4g} mm\n"
        "  {} boundary edges, {} non-manifold edges, {} components, {} inconsistently wound "
        "edges{}\n",
        mesh_path, s.vertices, s.triangles, s.input_triangles, s.degenerate_dropped,
        s.duplicates_dropped, s.area * 1e6, size.x(), size.y(), size.z(), s.boundary_edges,
        s.non_manifold_edges, s.components, s.inconsistent_edges,
        s.flipped_triangles ? fmt::format(" ({} triangles flipped)", s.flipped_triangles) : "");
    print_cad_faces(part_mesh.cad, part_mesh.faces, {});
  }
  return 0;
}

int run_sample(const CommonOptions& common, const std::string& mesh_path, const std::string& output,
               const CancelToken* cancel) {
  Progress progress(common.quiet);
  const PartSettings settings = part_settings_of(common);
  check_output_folder(output);
  const RunControl control = run_control(common.quiet, cancel);
  const Part part = Part::load(mesh_path, settings, control);
  io::write_points_ply(output, part.points().positions, part.points().normals);
  progress.say("wrote {}", output);
  if (common.json) {
    print_json(json{{"file", mesh_path},
                    {"output", output},
                    {"points", part.points().size()},
                    {"delta_max_m", settings.delta_max},
                    {"area_m2", part.mesh_stats().area},
                    {"target_points", part.sampling().target_count},
                    {"seed", common.seed},
                    {"seconds", part.sampling().seconds}});
  }
  return 0;
}

int run_simulate(const CommonOptions& common, const std::string& mesh_path,
                 const std::string& views_path, const CancelToken* cancel) {
  Progress progress(common.quiet);
  const PartSettings settings = part_settings_of(common);
  const std::vector<Pose> views = io::read_views_json(views_path);
  if (views.empty()) throw Error(with_file(views_path, "no views to simulate (the list is empty)"));
  const RunControl control = run_control(common.quiet, cancel);
  const Part part = Part::load(mesh_path, settings, control);
  const SimulationResult sim = part.simulate(views, common.threads);
  const std::size_t m = part.points().size();
  const double coverage = sim.visibility.total_coverage();
  progress.say("simulated {} views: union coverage {:.4f}, {} rays ({:.4f} s)", views.size(),
               coverage, sim.rays_cast, sim.seconds);
  if (common.json) {
    json per_view = json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
      per_view.push_back({{"index", v},
                          {"visible", sim.visible_counts[v]},
                          {"coverage", m ? double(sim.visible_counts[v]) / double(m) : 0.0}});
    }
    print_json(json{{"file", mesh_path},
                    {"views_file", views_path},
                    {"sensor", part.scanner().name},
                    {"points", m},
                    {"views", per_view},
                    {"union_coverage", coverage},
                    {"rays_cast", sim.rays_cast},
                    {"candidates", sim.candidates},
                    {"seconds", sim.seconds}});
  } else {
    for (std::size_t v = 0; v < views.size(); ++v) {
      std::cout << fmt::format("view {}: {} points visible\n", v, sim.visible_counts[v]);
    }
    std::cout << fmt::format("union coverage {:.4f} of {} points, {} rays cast, {:.4f} s\n",
                             coverage, m, sim.rays_cast, sim.seconds);
  }
  return 0;
}

PlanSettings plan_settings(const CommonOptions& common, const PlanCommandOptions& p) {
  PlanSettings s;
  s.method = parse_view_method(p.method);
  s.kappa = p.kappa;
  s.min_cov = p.min_cov;
  if (!p.delta_d.empty()) s.delta_d = flag_value("--delta-d", p.delta_d, parse_length_mm);
  if (!p.delta_beta.empty()) s.delta_beta = flag_value("--delta-beta", p.delta_beta, parse_angle);
  s.refine_steps = p.refine_steps;
  s.refine_starts = p.refine_starts;
  s.race_rounds = p.race_rounds;
  s.climb_rounds = p.climb_rounds;
  s.refine_sample = p.refine_sample;
  s.refine_sample_cap = p.refine_sample_cap;
  s.depth_shift = flag_value("--depth-shift", p.depth_shift, parse_length_mm);
  s.refine_shift = flag_value("--refine-shift", p.refine_shift, parse_length_mm);
  s.refine_tilt = flag_value("--refine-tilt", p.refine_tilt, parse_angle);
  s.evaluation_views = p.evaluation_views;
  s.coverage = p.coverage;
  s.scp_rounds = p.scp_rounds;
  s.bound_nodes = p.bound_nodes;
  s.scp_time = flag_value("--scp-time", p.scp_time, parse_duration);
  s.tour_rounds = p.tour_rounds;
  s.tour_time = flag_value("--tour-time", p.tour_time, parse_duration);
  s.certify = p.certify;
  s.require_coverage = p.require_coverage;
  s.allow_incomplete = p.allow_incomplete;
  s.certify_time = flag_value("--certify-time", p.certify_time, parse_duration);
  s.certify_method = p.certify_method == "integer-program" ? ExactCoverMethod::kIntegerProgram
                                                           : ExactCoverMethod::kBranchAndBound;
  s.cell = p.cell;
  s.capture_time = flag_value("--capture-time", p.capture_time, parse_duration);
  s.path_iterations = p.path_iterations;
  s.path_time = flag_value("--path-time", p.path_time, parse_duration);
  s.seed = common.seed;
  s.threads = common.threads;
  if (auto why = s.validate(); !why.empty()) throw Error(why);
  return s;
}

int run_plan(const CommonOptions& common, const std::string& mesh_path, const PlanCommandOptions& p,
             const CancelToken* cancel) {
  Progress progress(common.quiet);
  // Every option is checked before any work: settings, sensor, output folder.
  const PlanSettings settings = plan_settings(common, p);
  const PartSettings part_settings = part_settings_of(common);
  if (!settings.cell.empty() && p.output.empty())
    throw Error("--cell needs -o plan.json (the robot programs go beside it)");
  if (!p.output.empty()) check_output_folder(p.output);
  if (p.render && p.output.empty())
    throw Error("--render needs -o plan.json (the picture goes beside it)");
  const RunControl control = run_control(common.quiet, cancel);
  Part part = Part::load(mesh_path, part_settings, control);
  const PartPlan plan = p.measured.empty() ? plan_part(part, settings, control)
                                           : plan_measured(part, settings, p.measured, control);
  std::vector<std::string> files;
  if (!p.output.empty()) {
    files = write_plan(p.output, part, plan);
    progress.say("wrote {}", p.output);
  }
  const ViewPlan& vp = plan.views;
  if (common.json) {
    json summary = json::parse(plan_document(part, plan, files));
    summary.erase("viewpoints");
    print_json(summary);
  } else {
    std::cout << fmt::format(
        "{}: {} points, {} candidate views ({} poses simulated, {:.2f} M rays), C2 {:.3f} C4 "
        "{:.3f} C6 {:.3f} AUC {:.3f}, {:.3f} s\n",
        mesh_path, part.points().size(), vp.candidates.views.size(), vp.poses_simulated,
        1e-6 * double(vp.rays_cast), vp.evaluation.c2, vp.evaluation.c4, vp.evaluation.c6,
        vp.evaluation.auc, vp.timings.total);
    if (plan.selection) {
      std::cout << fmt::format(
          "selected {} views covering {:.2f} % ({}), tour {:.1f} s\n",
          plan.selection->cover.views.size(), 100 * plan.selection->cover.coverage,
          plan.selection->cover.optimal() ? "proved optimal"
                                          : to_string(plan.selection->cover.stop),
          plan.selection->tour.tour.cost);
      if (plan.gaps)
        std::cout << fmt::format("with the {} measured points: {:.2f} % of the part\n",
                                 plan.gaps->measured, 100 * plan.gaps->coverage_total);
    } else if (plan.cell_plan) {
      std::cout << fmt::format("cell {}: {} views covering {:.2f} %, cycle time {:.1f} s\n",
                               plan.cell->name, plan.cell_plan->ordered_views.size(),
                               100 * plan.cell_plan->cover.coverage,
                               plan.cell_plan->cycle.total_seconds);
    }
    if (!part.faces().empty()) print_cad_faces(part.cad(), part.faces(), face_coverage(part, plan));
  }
  if (p.render) {
    // The picture is drawn from the plan file just written, as `sightline render` would draw it.
    const std::filesystem::path png = std::filesystem::path(p.output).replace_extension(".png");
    const viewer::PlanFile pf = viewer::read_plan(p.output);
    const viewer::PlanCoverage cov = viewer::compute_coverage(pf, std::move(part), control);
    viewer::RenderOptions ro;
    ro.threads = common.threads;
    viewer::write_png(png, viewer::render_plan(cov, ro));
    progress.say("wrote {}", png.string());
  }
  // A cell plan with an unsolved leg cannot run as written: plan.json says so and carries no
  // programs; exit 3 (a script can tell it from a failure) unless --allow-incomplete.
  if (const std::string why = plan.incomplete_reason(); !why.empty()) {
    if (!settings.allow_incomplete) {
      std::fputs(("sightline: error: " + with_file(mesh_path, why) +
                  " (--allow-incomplete "
                  "accepts it)\n")
                     .c_str(),
                 stderr);
      return 3;
    }
    print_warning(with_file(mesh_path, why));
  }
  return 0;
}

int run_example(const std::string& shape, const std::string& output) {
  if (cad::is_cad_file(output)) {  // CAD examples, written by OpenCASCADE (docs/cad.md)
    check_output_folder(output);
    cad::Solid solid;
    if (shape == "bored-box") {
      solid = cad::BoxWithBore{Vec3(0.16, 0.12, 0.08), 0.025};
    } else if (shape == "pocket-box") {
      solid = cad::BoxWithPocket{Vec3(0.16, 0.12, 0.08), Vec3(0.08, 0.05, 0.04)};
    } else if (shape == "drilled-plate") {
      solid = cad::DrilledPlate{};
    } else {
      throw Error("unknown CAD example shape '" + shape +
                  "' (bored-box, pocket-box, drilled-plate)");
    }
    const std::string ext = std::filesystem::path(output).extension().string();
    const bool step = ext == ".step" || ext == ".stp" || ext == ".STEP" || ext == ".STP";
    cad::write_solid(solid, output, step ? cad::CadFormat::kStep : cad::CadFormat::kIges);
    std::fprintf(stderr, "[sightline] wrote %s (%s, millimetres)\n", output.c_str(),
                 step ? "STEP" : "IGES");
    return 0;
  }
  if (std::filesystem::path(output).extension() != ".ply")
    throw Error(with_file(output,
                          "example writes a PLY mesh (or a CAD part: .step .stp .iges "
                          ".igs): give a file name ending in .ply"));
  check_output_folder(output);
  std::optional<TriangleMesh> example = shapes::example(shape);
  if (!example)
    throw Error("unknown example shape '" + shape + "' (" + std::string(shapes::kExampleNames) +
                ")");
  TriangleMesh mesh = std::move(*example);
  mesh.transform(1000.0, Vec3::Zero());  // written in millimetres, the default input unit
  save_mesh_ply(output, mesh);
  std::fprintf(stderr, "[sightline] wrote %s (%zu triangles, millimetres)\n", output.c_str(),
               mesh.num_triangles());
  return 0;
}

}  // namespace sightline::cli

namespace sightline::cli {

namespace {

viewer::RenderOptions render_options(const CommonOptions& common, const ViewCommandOptions& v) {
  viewer::RenderOptions ro;
  const auto x = v.size.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t used = 0;
    ro.width = std::stoi(v.size.substr(0, x), &used);
    if (used != x) throw std::invalid_argument("width");
    ro.height = std::stoi(v.size.substr(x + 1), &used);
    if (used != v.size.size() - x - 1) throw std::invalid_argument("height");
  } catch (const std::exception&) {
    throw Error("--size must be WIDTHxHEIGHT in pixels (e.g. 1600x1200), got '" + v.size + "'");
  }
  ro.camera = v.camera;
  ro.threads = common.threads;
  if (auto why = ro.validate(); !why.empty()) throw Error(why);
  return ro;
}

}  // namespace

int run_view(const CommonOptions& common, const ViewCommandOptions& v, const CancelToken* cancel) {
  Progress progress(common.quiet);
  check_output_folder(v.output);
  const RunControl control = run_control(common.quiet, cancel);
  const viewer::PlanFile plan = viewer::read_plan(v.plan);
  const viewer::PlanCoverage cov = viewer::compute_coverage(plan, control);
  std::optional<viewer::CheckFile> check;
  viewer::ViewerOptions vo;
  if (!v.check.empty()) {
    check = viewer::read_check(v.check, cov.part);
    vo.check = &*check;
  }
  const std::string html = viewer::viewer_html(cov, vo);
  io::write_text_atomically(v.output, html);
  progress.say("wrote {} ({:.2f} MB)", v.output, double(html.size()) / 1e6);
  std::cout << fmt::format(
      "viewer: {} ({} views, coverage {:.2f} %, never measurable by any candidate {:.2f} % = "
      "{:.1f} mm^2{})\n",
      v.output, plan.selected.size(), 100 * cov.coverage, 100 * cov.never_fraction,
      cov.never_area * 1e6,
      check ? fmt::format("; check {}: measured {:.2f} %, {} unmeasured regions", v.check,
                          100 * check->coverage, check->regions_total)
            : std::string());
  return 0;
}

int run_render(const CommonOptions& common, const ViewCommandOptions& v,
               const CancelToken* cancel) {
  Progress progress(common.quiet);
  viewer::RenderOptions ro = render_options(common, v);
  check_output_folder(v.output);
  const RunControl control = run_control(common.quiet, cancel);
  const viewer::PlanFile plan = viewer::read_plan(v.plan);
  const viewer::PlanCoverage cov = viewer::compute_coverage(plan, control);
  std::optional<viewer::CheckFile> check;
  if (!v.check.empty()) {
    check = viewer::read_check(v.check, cov.part);
    ro.check = &*check;
  }
  const auto t0 = Clock::now();
  const viewer::Image img = viewer::render_plan(cov, ro);
  const double seconds = since(t0);
  viewer::write_png(v.output, img);
  progress.say("rendered {}x{} in {:.3f} s", img.width, img.height, seconds);
  if (common.json) {
    print_json(json{{"plan", v.plan},
                    {"output", v.output},
                    {"width", img.width},
                    {"height", img.height},
                    {"camera", ro.camera},
                    {"render_seconds", seconds},
                    {"coverage_seconds", cov.seconds}});
  } else {
    std::cout << fmt::format("picture: {}\n", v.output);
  }
  return 0;
}

}  // namespace sightline::cli
