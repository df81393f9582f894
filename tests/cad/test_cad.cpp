// The cad stage: solids generated and written to STEP / IGES by OpenCASCADE in the test, read
// back and tessellated. Oracles: analytic areas of the faces, the chordal and angular bounds on
// a cylinder (every tessellation vertex on the surface, every edge within the chordal deviation
// and the angular step), the units of the file, and topology of the cleaned mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "sightline/cad/cad.hpp"
#include "sightline/core/error.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "testing/temp_dir.hpp"

namespace fs = std::filesystem;

namespace sightline::cad {
namespace {

constexpr double kPi = std::numbers::pi;

fs::path temp_dir(const std::string& name) {
  return test_data::temp_dir("cad_" + name);
}

std::vector<double> sorted_areas(const CadMesh& m) {
  std::vector<double> a;
  for (const Face& f : m.faces) a.push_back(f.area);
  std::sort(a.begin(), a.end());
  return a;
}

// Tessellated area of each face id.
std::vector<double> face_mesh_areas(const CadMesh& m) {
  std::vector<double> a(m.faces.size(), 0.0);
  for (std::size_t t = 0; t < m.mesh.num_triangles(); ++t)
    a[m.mesh.face_ids[t]] += m.mesh.triangle_area(t);
  return a;
}

const Face& face_of_type(const CadMesh& m, const std::string& surface) {
  const auto it = std::find_if(m.faces.begin(), m.faces.end(),
                               [&](const Face& f) { return f.surface == surface; });
  EXPECT_NE(it, m.faces.end()) << "no " << surface << " face";
  return *it;
}

// The box with a through bore: 40 x 30 x 20 mm, bore radius 5 mm along z.
const BoxWithBore kBored{Vec3(0.04, 0.03, 0.02), 0.005};

std::vector<double> bored_exact_areas() {
  const double r = kBored.bore_radius, x = kBored.size.x(), y = kBored.size.y(),
               z = kBored.size.z();
  std::vector<double> a = {
      y * z, y * z, x * z, x * z, x * y - kPi * r * r, x * y - kPi * r * r, 2 * kPi * r * z};
  std::sort(a.begin(), a.end());
  return a;
}

// |tessellated - exact| for the bored box: the planar faces with the hole gain at most
// chordal x the hole's circumference each (the area between an arc and its chord is within the
// chord length x the sag), the bore (an inscribed polygonal prism) loses at most area x chordal / r
// (sin(phi) / phi >= cos(phi) = 1 - sag / r).
double bored_area_bound(double chordal) {
  const double r = kBored.bore_radius;
  const double bore = 2 * kPi * r * kBored.size.z();
  return 2 * chordal * 2 * kPi * r + bore * chordal / r;
}

TEST(Cad, RecognisesCadExtensions) {
  EXPECT_TRUE(is_cad_file("a/part.STEP"));
  EXPECT_TRUE(is_cad_file("part.stp"));
  EXPECT_TRUE(is_cad_file("part.Iges"));
  EXPECT_TRUE(is_cad_file("part.igs"));
  EXPECT_FALSE(is_cad_file("part.stl"));
  EXPECT_FALSE(is_cad_file("step"));
}

TEST(Cad, BoredBoxStepFacesAndAreasMatchTheAnalyticValues) {
  const fs::path dir = temp_dir("bored_step");
  const fs::path file = dir / "bored.step";
  write_solid(kBored, file, CadFormat::kStep);
  TessellationOptions o;
  o.chordal = 1e-4;
  const CadMesh m = read_cad(file, o);
  EXPECT_EQ(m.stats.format, "step");
  EXPECT_EQ(m.stats.file_unit, "millimetre");
  EXPECT_DOUBLE_EQ(m.stats.metres_per_unit, 1e-3);
  EXPECT_EQ(m.stats.solids, 1U);
  EXPECT_EQ(m.stats.open_shells, 0U);
  EXPECT_EQ(m.stats.loose_faces, 0U);
  EXPECT_TRUE(m.warnings.empty());
  ASSERT_EQ(m.faces.size(), 7U);
  const std::vector<double> exact = bored_exact_areas();
  const std::vector<double> got = sorted_areas(m);
  for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(got[i], exact[i], 1e-9 * exact[i]);
  EXPECT_EQ(std::count_if(m.faces.begin(), m.faces.end(),
                          [](const Face& f) { return f.surface == "plane"; }),
            6);
  EXPECT_EQ(face_of_type(m, "cylinder").solid, 0);

  // Total and per-face tessellated areas within the chordal bound of the exact ones.
  ASSERT_EQ(m.mesh.face_ids.size(), m.mesh.num_triangles());
  EXPECT_TRUE(m.mesh.validate().empty());
  double total = 0;
  for (double a : exact) total += a;
  const double bound = bored_area_bound(o.chordal);
  EXPECT_NEAR(m.mesh.area(), total, bound);
  EXPECT_GT(std::abs(m.mesh.area() - total), 0.0);  // it is a tessellation, not the surface
  const std::vector<double> per_face = face_mesh_areas(m);
  for (const Face& f : m.faces) {
    EXPECT_NEAR(per_face[f.id], f.area, bound) << "face " << f.id << " " << f.surface;
    EXPECT_GT(f.triangles, 0U);
  }
  // The bore's tessellation is inscribed: it loses area, never gains.
  const Face& bore = face_of_type(m, "cylinder");
  EXPECT_LT(per_face[bore.id], bore.area);
  EXPECT_GT(per_face[bore.id], bore.area * (1 - o.chordal / kBored.bore_radius));

  // Cleaned, the faces share their edge points: closed, one component, outward (volume > 0).
  MeshStatistics st;
  const TriangleMesh clean = clean_mesh(m.mesh, false, st);
  EXPECT_EQ(st.boundary_edges, 0U);
  EXPECT_EQ(st.non_manifold_edges, 0U);
  EXPECT_EQ(st.inconsistent_edges, 0U);
  EXPECT_EQ(st.components, 1U);
  ASSERT_EQ(clean.face_ids.size(), clean.num_triangles());
  double volume = 0;
  for (std::size_t t = 0; t < clean.num_triangles(); ++t)
    volume += clean.corner(t, 0).dot(clean.corner(t, 1).cross(clean.corner(t, 2))) / 6;
  const double exact_volume =
      kBored.size.prod() - kPi * std::pow(kBored.bore_radius, 2) * kBored.size.z();
  EXPECT_NEAR(volume, exact_volume, 0.01 * exact_volume);
}

TEST(Cad, CylinderTessellationKeepsTheChordalAndAngularBounds) {
  const fs::path dir = temp_dir("cylinder");
  const fs::path file = dir / "cyl.stp";
  const Cylinder c{0.01, 0.03};
  write_solid(c, file, CadFormat::kStep);
  for (const auto& [chordal, angular] :
       {std::pair{2e-5, 0.5}, std::pair{1e-3, 10 * kPi / 180}, std::pair{2e-4, 0.2}}) {
    TessellationOptions o;
    o.chordal = chordal;
    o.angular = angular;
    const CadMesh m = read_cad(file, o);
    ASSERT_EQ(m.faces.size(), 3U);
    const Face& side = face_of_type(m, "cylinder");
    EXPECT_NEAR(side.area, 2 * kPi * c.radius * c.height, 1e-12);
    double max_sag = 0, max_step = 0;
    for (std::size_t t = 0; t < m.mesh.num_triangles(); ++t) {
      if (m.mesh.face_ids[t] != side.id) continue;
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = m.mesh.corner(t, k), q = m.mesh.corner(t, (k + 1) % 3);
        EXPECT_NEAR(p.head<2>().norm(), c.radius, 1e-9);  // vertices on the surface
        const Vec3 mid = 0.5 * (p + q);
        max_sag = std::max(max_sag, c.radius - mid.head<2>().norm());
        const double step =
            std::abs(std::remainder(std::atan2(p.y(), p.x()) - std::atan2(q.y(), q.x()), 2 * kPi));
        max_step = std::max(max_step, step);
      }
    }
    EXPECT_LE(max_sag, chordal * (1 + 1e-6)) << "chordal " << chordal;
    EXPECT_LE(max_step, angular * (1 + 1e-6)) << "angular " << angular;
    // and not needlessly fine: some edge uses at least a third of what the tighter bound allows
    const double allowed = std::min(angular, 2 * std::acos(1 - chordal / c.radius));
    EXPECT_GT(max_step, allowed / 3);
  }
}

TEST(Cad, BlindPocketFacesAndAreas) {
  const fs::path dir = temp_dir("pocket");
  const fs::path file = dir / "pocket.step";
  const BoxWithPocket p{Vec3(0.04, 0.03, 0.02), Vec3(0.02, 0.01, 0.008)};
  write_solid(p, file, CadFormat::kStep);
  const CadMesh m = read_cad(file, {});
  ASSERT_EQ(m.faces.size(), 11U);
  const double x = p.size.x(), y = p.size.y(), z = p.size.z();
  const double px = p.pocket.x(), py = p.pocket.y(), d = p.pocket.z();
  std::vector<double> exact = {y * z,  y * z,  x * z,  x * z,  x * y - px * py, x * y,
                               py * d, py * d, px * d, px * d, px * py};
  std::sort(exact.begin(), exact.end());
  const std::vector<double> got = sorted_areas(m);
  for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(got[i], exact[i], 1e-9 * exact[i]);
  // All planar: the tessellation is exact.
  const std::vector<double> per_face = face_mesh_areas(m);
  for (const Face& f : m.faces) {
    EXPECT_EQ(f.surface, "plane");
    EXPECT_NEAR(per_face[f.id], f.area, 1e-12);
  }
}

TEST(Cad, IgesOfTheSameSolidGivesTheSameFigures) {
  const fs::path dir = temp_dir("iges");
  write_solid(kBored, dir / "bored.step", CadFormat::kStep);
  write_solid(kBored, dir / "bored.igs", CadFormat::kIges);
  write_solid(kBored, dir / "bored_inch.iges", CadFormat::kIges, "IN");
  TessellationOptions o;
  o.chordal = 1e-4;
  const CadMesh step = read_cad(dir / "bored.step", o);
  for (const char* name : {"bored.igs", "bored_inch.iges"}) {
    SCOPED_TRACE(name);
    const CadMesh iges = read_cad(dir / name, o);
    EXPECT_EQ(iges.stats.format, "iges");
    // Trimmed surfaces have no shell: they are sewn (and reported).
    EXPECT_EQ(iges.stats.loose_faces, 7U);
    EXPECT_EQ(iges.stats.sewn_faces, 7U);
    EXPECT_EQ(iges.stats.open_shells, 0U);
    ASSERT_EQ(iges.faces.size(), step.faces.size());
    // Face by face in the same order; IGES writes the bore as a surface of revolution.
    const std::vector<double> ta = face_mesh_areas(step), tb = face_mesh_areas(iges);
    for (std::size_t i = 0; i < step.faces.size(); ++i) {
      const Face &f = step.faces[i], &g = iges.faces[i];
      EXPECT_NEAR(g.area, f.area, 1e-6 * f.area) << "face " << i;
      EXPECT_TRUE(g.surface == f.surface || (f.surface == "cylinder" && g.surface == "revolution"))
          << f.surface << " vs " << g.surface;
      EXPECT_NEAR(tb[i], ta[i], bored_area_bound(o.chordal)) << "face " << i;
    }
    EXPECT_NEAR(iges.mesh.area(), step.mesh.area(), bored_area_bound(o.chordal));
    const BoundingBox bs = step.mesh.bounds(), bi = iges.mesh.bounds();
    EXPECT_LT((bs.min - bi.min).norm(), 1e-7);
    EXPECT_LT((bs.max - bi.max).norm(), 1e-7);
    MeshStatistics st;
    clean_mesh(iges.mesh, false, st);
    EXPECT_EQ(st.boundary_edges, 0U);  // sewn: watertight
  }
  EXPECT_EQ(read_cad(dir / "bored_inch.iges", o).stats.file_unit, "inch");
}

void expect_error(const fs::path& file, const std::string& words) {
  try {
    (void)read_cad(file, {});
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file.string() + ": ", 0), 0U) << what;
    EXPECT_NE(what.find(words), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

// The same solid written by OpenCASCADE in inches and in metres (STEP and IGES): read back, it
// has the same size in metres as the millimetre file (the box's edges, the faces' exact areas)
// and the unit the file states is reported.
TEST(Cad, StepAndIgesInInchesAndMetresReadBackAtTheSameSize) {
  const fs::path dir = temp_dir("units");
  TessellationOptions o;
  o.chordal = 1e-4;
  write_solid(kBored, dir / "mm.step", CadFormat::kStep, "MM");
  const CadMesh mm = read_cad(dir / "mm.step", o);
  EXPECT_EQ(mm.stats.file_unit, "millimetre");
  const std::vector<double> exact = bored_exact_areas();
  struct Case {
    const char* file;
    CadFormat format;
    const char* unit;
    const char* stated;
  };
  for (const Case& c : {Case{"in.step", CadFormat::kStep, "IN", "inch"},
                        Case{"m.step", CadFormat::kStep, "M", "metre"},
                        Case{"in.igs", CadFormat::kIges, "IN", "inch"},
                        Case{"mm.igs", CadFormat::kIges, "MM", "millimetre"},
                        Case{"m.igs", CadFormat::kIges, "M", "metre"}}) {
    SCOPED_TRACE(c.file);
    write_solid(kBored, dir / c.file, c.format, c.unit);
    const CadMesh m = read_cad(dir / c.file, o);
    EXPECT_EQ(m.stats.file_unit, c.stated);
    // The box's edges, from the tessellation's bounds: the planar faces' vertices are the box's
    // corners, exactly (up to the file's digits).
    const BoundingBox b = m.mesh.bounds();
    EXPECT_NEAR((b.min - Vec3::Zero()).norm(), 0.0, 1e-9);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.size()[k], kBored.size[k], 1e-9) << "axis " << k;
    ASSERT_EQ(m.faces.size(), exact.size());
    const std::vector<double> got = sorted_areas(m);
    for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(got[i], exact[i], 1e-6 * exact[i]);
    // The same chordal deviation in metres: the same tessellation, so the same area.
    EXPECT_NEAR(m.mesh.area(), mm.mesh.area(), bored_area_bound(o.chordal));
  }
}

// Faces OpenCASCADE cannot tessellate (no area: their corners on one line) are dropped with one
// warning that says how many and which; the rest of the part is kept whole. With nothing left
// to tessellate, the file is refused in one line.
TEST(Cad, FacesThatCannotBeTessellatedAreDroppedWithAWarningNamingThem) {
  const fs::path dir = temp_dir("degenerate");
  const BoxWithDegenerateFaces bad{Vec3(0.04, 0.03, 0.02), 2, true};
  write_solid(bad, dir / "bad.step", CadFormat::kStep);
  const CadMesh m = read_cad(dir / "bad.step", {});
  ASSERT_EQ(m.faces.size(), 8U);
  // Which faces have no area, independently of the reader's verdict.
  std::vector<std::uint32_t> zero_area;
  for (const Face& f : m.faces)
    if (f.area < 1e-15) zero_area.push_back(f.id);
  ASSERT_EQ(zero_area.size(), 2U);
  EXPECT_EQ(m.stats.dropped_faces, 2U);
  // The box and the loose faces are one part: the box's faces bound solid 0, the others none.
  EXPECT_EQ(m.stats.solids, 1U);
  for (const Face& f : m.faces) {
    const bool degenerate = std::count(zero_area.begin(), zero_area.end(), f.id) > 0;
    EXPECT_EQ(f.triangles == 0, degenerate) << "face " << f.id;
    EXPECT_EQ(f.solid, degenerate ? -1 : 0) << "face " << f.id;
  }
  const auto warning = std::find_if(m.warnings.begin(), m.warnings.end(), [](const auto& w) {
    return w.find("could not be tessellated") != std::string::npos;
  });
  ASSERT_NE(warning, m.warnings.end());
  EXPECT_EQ(warning->rfind("2 of 8 faces could not be tessellated and were dropped", 0), 0U)
      << *warning;
  for (const std::uint32_t id : zero_area)
    EXPECT_NE(warning->find(" " + std::to_string(id) + " (plane, "), std::string::npos) << *warning;
  EXPECT_EQ(warning->find('\n'), std::string::npos);
  // No triangle carries a dropped face; the box is whole: its area, closed.
  for (const std::uint32_t f : m.mesh.face_ids)
    EXPECT_EQ(std::count(zero_area.begin(), zero_area.end(), f), 0);
  const Vec3 s = bad.size;
  EXPECT_NEAR(m.mesh.area(), 2 * (s.x() * s.y() + s.y() * s.z() + s.x() * s.z()), 1e-12);
  MeshStatistics st;
  clean_mesh(m.mesh, false, st);
  EXPECT_EQ(st.boundary_edges, 0U);

  // Only faces that cannot be tessellated: an error naming the file and the count.
  write_solid(BoxWithDegenerateFaces{Vec3(0.04, 0.03, 0.02), 3, false}, dir / "only.step",
              CadFormat::kStep);
  expect_error(dir / "only.step", "OpenCASCADE could not tessellate any of the 3 faces");
}

TEST(Cad, OpenShellIsKeptWithAWarning) {
  const fs::path dir = temp_dir("open");
  write_solid(OpenBox{Vec3(0.04, 0.03, 0.02)}, dir / "open.step", CadFormat::kStep);
  const CadMesh m = read_cad(dir / "open.step", {});
  EXPECT_EQ(m.faces.size(), 5U);
  EXPECT_EQ(m.stats.open_shells, 1U);
  EXPECT_EQ(m.stats.free_edges, 4U);
  ASSERT_EQ(m.warnings.size(), 1U);
  EXPECT_NE(m.warnings[0].find("open (4 free edges)"), std::string::npos) << m.warnings[0];
  EXPECT_NEAR(m.mesh.area(), 0.04 * 0.03 + 2 * 0.03 * 0.02 + 2 * 0.04 * 0.02, 1e-12);
}

TEST(Cad, BadFilesGiveOneLineErrorsNamingTheFile) {
  const fs::path dir = temp_dir("bad");
  expect_error(dir / "missing.step", "no such file");
  std::ofstream(dir / "empty.step").close();
  expect_error(dir / "empty.step", "the file is empty");
  std::ofstream(dir / "garbage.step") << "this is not a STEP file\n";
  expect_error(dir / "garbage.step", "not a readable STEP file");
  std::ofstream(dir / "garbage.igs") << "this is not an IGES file either\n";
  expect_error(dir / "garbage.igs", "IGES");
  // A valid STEP file whose data section holds no shape.
  std::ofstream(dir / "noshape.step")
      << "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_NAME('a','',(''),(''),'',"
         "'','');\nFILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n"
         "#1=CARTESIAN_POINT('',(0.,0.,0.));\nENDSEC;\nEND-ISO-10303-21;\n";
  expect_error(dir / "noshape.step", "no shape");
  fs::create_directories(dir / "folder.step");
  expect_error(dir / "folder.step", "is a directory");
  // A chordal deviation in the wrong unit.
  write_solid(kBored, dir / "bored.step", CadFormat::kStep);
  TessellationOptions o;
  o.chordal = 1e-9;
  EXPECT_THROW((void)read_cad(dir / "bored.step", o), Error);
  o.chordal = -1;
  EXPECT_THROW((void)read_cad(dir / "bored.step", o), Error);
}

TEST(Cad, WriterRefusesImpossibleSolids) {
  const fs::path dir = temp_dir("writer");
  EXPECT_THROW(
      write_solid(BoxWithBore{Vec3(0.01, 0.01, 0.01), 0.006}, dir / "x.step", CadFormat::kStep),
      Error);
  EXPECT_THROW(write_solid(Cylinder{0.01, 0.01}, dir / "x.step", CadFormat::kStep, "FT"), Error);
  EXPECT_THROW(write_solid(BoxWithDegenerateFaces{Vec3(0.01, 0.01, 0.01), 0, false}, dir / "x.step",
                           CadFormat::kStep),
               Error);
  EXPECT_FALSE(fs::exists(dir / "x.step"));
  EXPECT_THROW(write_solid(Cylinder{0.01, 0.01}, dir / "no_folder" / "x.step", CadFormat::kStep),
               Error);
}

}  // namespace
}  // namespace sightline::cad
