// read_cad: STEP and IGES through OpenCASCADE 7.6 -> one triangle mesh with a face id per
// triangle. OpenCASCADE's types stay in this stage's translation units (docs/cad.md).
#include <fmt/core.h>
#include <fmt/format.h>
#include <BRepAdaptor_Surface.hxx>
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_Context.hxx>
#include <BRepMesh_DelabellaMeshAlgoFactory.hxx>
#include <BRepMesh_FaceDiscret.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_GlobalSection.hxx>
#include <IGESData_IGESModel.hxx>
#include <Poly_PolygonOnTriangulation.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <UnitsMethods.hxx>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <new>
#include <numeric>

#include "cad/occt_quiet.hpp"
#include "sightline/cad/cad.hpp"
#include "sightline/core/error.hpp"

namespace sightline::cad {

bool is_cad_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".step" || ext == ".stp" || ext == ".iges" || ext == ".igs";
}

std::string TessellationOptions::validate() const {
  if (!std::isfinite(chordal) || !(chordal > 0))
    return fmt::format("the chordal deviation must be a length > 0, got {:.4g} mm", chordal * 1e3);
  if (!std::isfinite(angular) || !(angular > 0) || !(angular <= 1.5707963267948966))
    return fmt::format("the angular deviation must be an angle in (0, 90] deg, got {:.4g} deg",
                       angular * 57.29577951308232);
  if (!std::isfinite(fit_length) || fit_length < 0)
    return fmt::format("fit_length must be a length >= 0, got {:.4g} mm", fit_length * 1e3);
  if (!std::isfinite(max_size_ratio) || !(max_size_ratio >= 1))
    return "max_size_ratio must be >= 1";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

const char* surface_name(GeomAbs_SurfaceType t) {
  switch (t) {
    case GeomAbs_Plane:
      return "plane";
    case GeomAbs_Cylinder:
      return "cylinder";
    case GeomAbs_Cone:
      return "cone";
    case GeomAbs_Sphere:
      return "sphere";
    case GeomAbs_Torus:
      return "torus";
    case GeomAbs_BezierSurface:
      return "bezier";
    case GeomAbs_BSplineSurface:
      return "bspline";
    case GeomAbs_SurfaceOfRevolution:
      return "revolution";
    case GeomAbs_SurfaceOfExtrusion:
      return "extrusion";
    case GeomAbs_OffsetSurface:
      return "offset";
    default:
      return "other";
  }
}

// The shape of the file, its format and its unit.
struct ReadShape {
  TopoDS_Shape shape;
  std::string format;
  std::string unit;
  double metres_per_unit = 1e-3;
};

ReadShape read_step(const std::string& file) {
  ReadShape out;
  out.format = "step";
  STEPControl_Reader reader;
  if (reader.ReadFile(file.c_str()) != IFSelect_RetDone)
    throw Error("not a readable STEP file (OpenCASCADE could not parse it)");
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  if (lengths.Length() > 0) out.unit = lower(lengths.First().ToCString());
  if (reader.NbRootsForTransfer() == 0) throw Error("the STEP file has no shape to transfer");
  reader.TransferRoots();
  if (reader.NbShapes() == 0) throw Error("no shape could be transferred from the STEP file");
  out.shape = reader.OneShape();
  // OpenCASCADE converts the file's unit to its system unit (millimetres unless changed).
  out.metres_per_unit = reader.SystemLengthUnit() * 1e-3;
  return out;
}

ReadShape read_iges(const std::string& file) {
  ReadShape out;
  out.format = "iges";
  IGESControl_Reader reader;
  if (reader.ReadFile(file.c_str()) != IFSelect_RetDone)
    throw Error("not a readable IGES file (OpenCASCADE could not parse it)");
  const Handle(IGESData_IGESModel) model = reader.IGESModel();
  if (!model.IsNull()) {
    // The global section's unit flag, named as STEP names units; its unit name when the flag is
    // 3 ("named in the file") or unknown.
    static const char* const kUnits[] = {nullptr, "inch",       "millimetre", nullptr,
                                         "foot",  "mile",       "metre",      "kilometre",
                                         "mil",   "micrometre", "centimetre", "microinch"};
    const int flag = model->GlobalSection().UnitFlag();
    if (flag >= 1 && flag <= 11 && kUnits[flag] != nullptr) {
      out.unit = kUnits[flag];
    } else {
      const Handle(TCollection_HAsciiString) name = model->GlobalSection().UnitName();
      if (!name.IsNull()) out.unit = lower(name->ToCString());
    }
  }
  if (reader.NbRootsForTransfer() == 0) throw Error("the IGES file has no shape to transfer");
  reader.TransferRoots();
  if (reader.NbShapes() == 0) throw Error("no shape could be transferred from the IGES file");
  out.shape = reader.OneShape();
  out.metres_per_unit = UnitsMethods::GetCasCadeLengthUnit() * 1e-3;
  return out;
}

// Free edges of a shell: bounding one face only (not degenerate, not a seam of that face).
std::size_t free_edges(const TopoDS_Shape& shell) {
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndUniqueAncestors(shell, TopAbs_EDGE, TopAbs_FACE, edge_faces);
  std::size_t n = 0;
  for (int i = 1; i <= edge_faces.Extent(); ++i) {
    const TopoDS_Edge& e = TopoDS::Edge(edge_faces.FindKey(i));
    const TopTools_ListOfShape& faces = edge_faces(i);
    if (faces.Extent() != 1 || BRep_Tool::Degenerated(e)) continue;
    if (BRep_Tool::IsClosed(e, TopoDS::Face(faces.First()))) continue;
    ++n;
  }
  return n;
}

std::size_t count(const TopoDS_Shape& s, TopAbs_ShapeEnum what) {
  TopTools_IndexedMapOfShape m;
  TopExp::MapShapes(s, what, m);
  return static_cast<std::size_t>(m.Extent());
}

// Loose faces (in no shell) sewn into shells; `faces` (the file's faces by id) are replaced by
// their sewn versions. Returns the new shape.
TopoDS_Shape sew_loose_faces(const TopoDS_Shape& shape, std::vector<TopoDS_Face>& faces,
                             const std::vector<char>& loose, double tolerance, CadMesh& out) {
  BRepBuilderAPI_Sewing sewing(tolerance);
  for (std::size_t i = 0; i < faces.size(); ++i)
    if (loose[i]) sewing.Add(faces[i]);
  sewing.Perform();
  const TopoDS_Shape sewn = sewing.SewedShape();
  if (sewn.IsNull()) {
    out.warnings.push_back(
        fmt::format("{} loose faces could not be sewn: kept unsewn", out.stats.loose_faces));
    return shape;
  }
  // The new part: the solids and shells as read, and the sewn faces.
  BRep_Builder builder;
  TopoDS_Compound part;
  builder.MakeCompound(part);
  TopTools_IndexedMapOfShape in_shell;
  for (TopExp_Explorer e(shape, TopAbs_SOLID); e.More(); e.Next()) builder.Add(part, e.Current());
  for (TopExp_Explorer e(shape, TopAbs_SHELL, TopAbs_SOLID); e.More(); e.Next())
    builder.Add(part, e.Current());
  builder.Add(part, sewn);
  std::size_t sewn_count = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!loose[i]) continue;
    if (!sewing.IsModifiedSubShape(faces[i])) continue;
    const TopoDS_Shape m = sewing.ModifiedSubShape(faces[i]);
    if (!m.IsNull() && m.ShapeType() == TopAbs_FACE) faces[i] = TopoDS::Face(m);
  }
  TopTools_IndexedMapOfShape sewn_shells;
  TopExp::MapShapes(sewn, TopAbs_SHELL, sewn_shells);
  for (int s = 1; s <= sewn_shells.Extent(); ++s) sewn_count += count(sewn_shells(s), TopAbs_FACE);
  out.stats.sewn_faces = sewn_count;
  out.warnings.push_back(fmt::format("{} loose faces (in no shell) sewn into {} shells",
                                     out.stats.loose_faces, sewn_shells.Extent()));
  return part;
}

// Neighbouring faces discretise their common edge at the same parameters, but each face computes
// those nodes from its own surface: where the B-rep has gaps within its tolerance (IGES, sewn
// faces) they differ slightly and the tessellation would have cracks. Every edge's nodes are
// welded to those of its first occurrence (index by index along the edge), so cleaning merges
// them exactly. `base[i]` is the first vertex of face i's nodes in `mesh`.
void weld_edges(const std::vector<TopoDS_Face>& faces, const std::vector<std::uint32_t>& base,
                const std::vector<char>& meshed, TriangleMesh& mesh) {
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0U);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // Per edge (by identity): the global vertex indices of its first occurrence.
  TopTools_IndexedMapOfShape edges;
  std::vector<std::vector<std::uint32_t>> first;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!meshed[i]) continue;
    TopLoc_Location loc;
    const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(faces[i], loc);
    for (TopExp_Explorer e(faces[i], TopAbs_EDGE); e.More(); e.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(e.Current());
      const Handle(Poly_PolygonOnTriangulation)& poly =
          BRep_Tool::PolygonOnTriangulation(edge, tri, loc);
      if (poly.IsNull()) continue;
      std::vector<std::uint32_t> nodes;
      for (int k = 1; k <= poly->NbNodes(); ++k)
        nodes.push_back(base[i] + static_cast<std::uint32_t>(poly->Node(k) - 1));
      const int at = edges.Add(edge);
      if (at > static_cast<int>(first.size())) {
        first.push_back(std::move(nodes));
        continue;
      }
      const std::vector<std::uint32_t>& ref = first[static_cast<std::size_t>(at - 1)];
      if (ref.size() != nodes.size()) continue;
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        const std::uint32_t a = find(ref[k]), b = find(nodes[k]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    mesh.vertices[v] = mesh.vertices[find(static_cast<std::uint32_t>(v))];
}

}  // namespace

CadMesh read_cad(const std::filesystem::path& path, const TessellationOptions& options,
                 const CancelToken* cancel) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  if (const std::string why = options.validate(); !why.empty())
    throw Error(with_file(name, "invalid tessellation options: " + why));
  CadMesh out;
  try {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error("no such file");
    if (fs::is_directory(path, ec)) throw Error("is a directory, not a CAD file");
    if (!fs::is_regular_file(path, ec))
      throw Error("not a regular file (a device, pipe or socket), not a CAD file");
    if (fs::file_size(path, ec) == 0) throw Error("the file is empty");
    if (!is_cad_file(path)) throw Error("not a CAD file name (supported: .step .stp .iges .igs)");
    silence_opencascade();
    throw_if_cancelled(cancel);

    const auto t_read = Clock::now();
    const std::string ext = lower(path.extension().string());
    ReadShape rs = (ext == ".step" || ext == ".stp") ? read_step(name) : read_iges(name);
    out.stats.format = rs.format;
    out.stats.file_unit = rs.unit;
    out.stats.metres_per_unit = rs.metres_per_unit;
    out.stats.read_seconds = since(t_read);
    if (rs.shape.IsNull()) throw Error("the file holds an empty shape");
    throw_if_cancelled(cancel);

    const auto t_mesh = Clock::now();
    TopTools_IndexedMapOfShape face_map;
    TopExp::MapShapes(rs.shape, TopAbs_FACE, face_map);
    if (face_map.Extent() == 0) {
      throw Error(fmt::format("no faces: the shape has {} edges and {} vertices but no surface",
                              count(rs.shape, TopAbs_EDGE), count(rs.shape, TopAbs_VERTEX)));
    }
    std::vector<TopoDS_Face> faces;
    for (int i = 1; i <= face_map.Extent(); ++i) faces.push_back(TopoDS::Face(face_map(i)));
    out.stats.faces = faces.size();

    // Loose faces: in no shell.
    TopTools_IndexedMapOfShape shell_faces;
    for (TopExp_Explorer e(rs.shape, TopAbs_SHELL); e.More(); e.Next())
      TopExp::MapShapes(e.Current(), TopAbs_FACE, shell_faces);
    std::vector<char> loose(faces.size(), 0);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      loose[i] = shell_faces.Contains(faces[i]) ? 0 : 1;
      out.stats.loose_faces += loose[i];
    }

    Bnd_Box box;
    BRepBndLib::AddOptimal(rs.shape, box, false, false);
    if (box.IsVoid()) throw Error("the shape has no extent");
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    const double longest = std::max({x1 - x0, y1 - y0, z1 - z0});  // file coordinates
    const double diagonal =
        std::sqrt((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0) + (z1 - z0) * (z1 - z0));
    if (!(longest > 0) || !std::isfinite(longest)) throw Error("the shape has zero extent");
    // The chordal deviation in file coordinates: metres at the final size -> file units.
    const double final_per_file =
        options.fit_length > 0 ? options.fit_length / longest : rs.metres_per_unit;
    const double chordal = options.chordal / final_per_file;
    out.stats.chordal_file = chordal;
    if (longest / chordal > options.max_size_ratio) {
      throw Error(fmt::format(
          "a chordal deviation of {:.4g} mm on a part of {:.4g} mm is too fine (more than {:.3g} "
          "x; check --chordal, --units and --fit)",
          options.chordal * 1e3, longest * final_per_file * 1e3, options.max_size_ratio));
    }

    TopoDS_Shape shape = rs.shape;
    if (options.sew && out.stats.loose_faces > 1)
      shape = sew_loose_faces(shape, faces, loose, 1e-4 * diagonal, out);
    throw_if_cancelled(cancel);

    // Each face as it is oriented in the final shape (sewing may have reoriented loose faces).
    TopTools_IndexedMapOfShape final_faces;
    TopExp::MapShapes(shape, TopAbs_FACE, final_faces);
    for (TopoDS_Face& f : faces) {
      const int at = final_faces.FindIndex(f);
      if (at > 0) f = TopoDS::Face(final_faces(at));
    }

    // Shells: open ones are kept (a sheet has no inside) with a warning.
    TopTools_IndexedMapOfShape solids, shells;
    TopExp::MapShapes(shape, TopAbs_SOLID, solids);
    TopExp::MapShapes(shape, TopAbs_SHELL, shells);
    out.stats.solids = static_cast<std::size_t>(solids.Extent());
    out.stats.shells = static_cast<std::size_t>(shells.Extent());
    for (int s = 1; s <= shells.Extent(); ++s) {
      const std::size_t n = free_edges(shells(s));
      if (n == 0) continue;
      ++out.stats.open_shells;
      out.stats.free_edges += n;
      out.warnings.push_back(fmt::format(
          "shell {} is open ({} free edges): its {} faces are kept as surfaces without an inside",
          s - 1, n, count(shells(s), TopAbs_FACE)));
    }
    std::vector<int> solid_of(faces.size(), -1);
    for (int s = 1; s <= solids.Extent(); ++s) {
      TopTools_IndexedMapOfShape m;
      TopExp::MapShapes(solids(s), TopAbs_FACE, m);
      for (std::size_t i = 0; i < faces.size(); ++i)
        if (solid_of[i] < 0 && m.Contains(faces[i])) solid_of[i] = s - 1;
    }

    // OpenCASCADE's Delabella triangulator: the same triangles as its default Delaunay on these
    // faces, 7x faster on a plate with 192 holes (3.5 s -> 0.5 s; docs/cad.md).
    Handle(BRepMesh_Context) context = new BRepMesh_Context();
    context->SetFaceDiscret(new BRepMesh_FaceDiscret(new BRepMesh_DelabellaMeshAlgoFactory()));
    BRepMesh_IncrementalMesh mesher;
    mesher.SetShape(shape);
    mesher.ChangeParameters().Deflection = chordal;
    mesher.ChangeParameters().Angle = options.angular;
    mesher.ChangeParameters().InParallel = true;
    mesher.Perform(context);
    throw_if_cancelled(cancel);

    const double k = rs.metres_per_unit;
    TriangleMesh& mesh = out.mesh;
    constexpr std::size_t kListedDropped = 20;  // faces named in the warning
    std::vector<std::string> dropped;
    std::vector<std::uint32_t> base(faces.size(), 0);
    std::vector<char> meshed(faces.size(), 0);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const TopoDS_Face& face = faces[i];
      Face info;
      info.id = static_cast<std::uint32_t>(i);
      info.solid = solid_of[i];
      try {
        info.surface = surface_name(BRepAdaptor_Surface(face, false).GetType());
        GProp_GProps props;
        BRepGProp::SurfaceProperties(face, props);
        info.area = std::abs(props.Mass()) * k * k;
      } catch (const Standard_Failure&) {
        info.surface = info.surface.empty() ? "other" : info.surface;
      }
      TopLoc_Location loc;
      const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, loc);
      if (tri.IsNull() || tri->NbTriangles() == 0) {
        ++out.stats.dropped_faces;
        if (dropped.size() < kListedDropped)
          dropped.push_back(fmt::format("{} ({}, {:.4g} mm^2)", i, info.surface, info.area * 1e6));
        out.faces.push_back(info);
        continue;
      }
      const gp_Trsf trsf = loc.Transformation();
      base[i] = static_cast<std::uint32_t>(mesh.vertices.size());
      meshed[i] = 1;
      for (int n = 1; n <= tri->NbNodes(); ++n) {
        const gp_Pnt p = tri->Node(n).Transformed(trsf);
        mesh.vertices.emplace_back(p.X() * k, p.Y() * k, p.Z() * k);
      }
      const bool reversed = face.Orientation() == TopAbs_REVERSED;
      for (int t = 1; t <= tri->NbTriangles(); ++t) {
        int a, b, c;
        tri->Triangle(t).Get(a, b, c);
        if (reversed) std::swap(b, c);
        mesh.triangles.push_back({base[i] + static_cast<std::uint32_t>(a - 1),
                                  base[i] + static_cast<std::uint32_t>(b - 1),
                                  base[i] + static_cast<std::uint32_t>(c - 1)});
        mesh.face_ids.push_back(info.id);
      }
      info.triangles = static_cast<std::size_t>(tri->NbTriangles());
      out.faces.push_back(info);
    }
    if (mesh.triangles.empty())
      throw Error(
          fmt::format("OpenCASCADE could not tessellate any of the {} faces", faces.size()));
    if (out.stats.dropped_faces > 0) {
      std::string list = fmt::format("{}", fmt::join(dropped, ", "));
      if (out.stats.dropped_faces > dropped.size())
        list += fmt::format(" and {} more", out.stats.dropped_faces - dropped.size());
      out.warnings.push_back(fmt::format(
          "{} of {} faces could not be tessellated and were dropped (no triangles, no points): "
          "{} {}",
          out.stats.dropped_faces, faces.size(), out.stats.dropped_faces == 1 ? "face" : "faces",
          list));
    }
    weld_edges(faces, base, meshed, mesh);
    out.stats.tessellation_seconds = since(t_mesh);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    throw Error(with_file(name, e.what()));
  } catch (const Standard_Failure& e) {
    throw Error(with_file(name, fmt::format("OpenCASCADE failed: {}", e.GetMessageString())));
  } catch (const std::bad_alloc&) {
    throw Error(with_file(name, "out of memory while reading the CAD file"));
  } catch (const std::filesystem::filesystem_error& e) {
    throw Error(with_file(name, e.code().message()));
  }
  return out;
}

}  // namespace sightline::cad
