// Generated solids written to STEP or IGES by OpenCASCADE (test oracles, examples, benchmark
// parts), and the silencing of OpenCASCADE's console output.
#include <fmt/core.h>
#include <unistd.h>
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepGProp.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRep_Builder.hxx>
#include <GProp_GProps.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <StepData_StepModel.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Shell.hxx>
#include <gp_Ax2.hxx>
#include <gp_Pln.hxx>

#include <algorithm>
#include <cmath>
#include <functional>
#include <mutex>
#include <thread>

#include "cad/occt_quiet.hpp"
#include "sightline/cad/cad.hpp"
#include "sightline/core/error.hpp"

namespace sightline::cad {

void silence_opencascade() {
  static std::once_flag once;
  std::call_once(once, [] {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  });
}

namespace {

// Millimetres: OpenCASCADE's modelling unit.
constexpr double kMm = 1e3;

// OpenCASCADE 7.6's STEP writer takes its length unit from the process-wide parameter
// "write.step.unit" (when the writer is made) and from its model; both are set here, under a
// lock, and the parameter is put back to millimetres afterwards.
std::mutex step_unit_mutex;

bool write_step(const TopoDS_Shape& shape, const std::filesystem::path& file,
                const std::string& unit) {
  const char* name = unit == "IN" ? "INCH" : unit.c_str();  // OpenCASCADE's spelling
  const double mm_per_unit = unit == "IN" ? 25.4 : unit == "M" ? 1000.0 : 1.0;
  STEPControl_Controller::Init();  // registers the parameters
  std::lock_guard lock(step_unit_mutex);
  struct Restore {
    ~Restore() { Interface_Static::SetCVal("write.step.unit", "MM"); }
  } restore;
  if (!Interface_Static::SetCVal("write.step.unit", name))
    throw Error("OpenCASCADE does not take the STEP unit " + unit);
  STEPControl_Writer writer;
  writer.Model()->SetWriteLengthUnit(mm_per_unit);
  return writer.Transfer(shape, STEPControl_AsIs) == IFSelect_RetDone &&
         writer.Write(file.c_str()) == IFSelect_RetDone;
}

TopoDS_Shape box(const Vec3& size) {
  return BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), size.x() * kMm, size.y() * kMm, size.z() * kMm)
      .Shape();
}

TopoDS_Shape cut_all(const TopoDS_Shape& base, const TopTools_ListOfShape& tools) {
  BRepAlgoAPI_Cut cut;
  TopTools_ListOfShape args;
  args.Append(base);
  cut.SetArguments(args);
  cut.SetTools(tools);
  cut.Build();
  if (!cut.IsDone()) throw Error("OpenCASCADE's boolean cut failed");
  return cut.Shape();
}

TopoDS_Shape make(const BoxWithBore& s) {
  TopTools_ListOfShape tools;
  const double h = s.size.z() * kMm;
  tools.Append(
      BRepPrimAPI_MakeCylinder(
          gp_Ax2(gp_Pnt(s.size.x() * kMm / 2, s.size.y() * kMm / 2, -0.5 * h), gp_Dir(0, 0, 1)),
          s.bore_radius * kMm, 2 * h)
          .Shape());
  return cut_all(box(s.size), tools);
}

TopoDS_Shape make(const Cylinder& s) {
  return BRepPrimAPI_MakeCylinder(s.radius * kMm, s.height * kMm).Shape();
}

TopoDS_Shape make(const BoxWithPocket& s) {
  TopTools_ListOfShape tools;
  const Vec3 c = s.size * kMm;
  const Vec3 p = s.pocket * kMm;
  tools.Append(BRepPrimAPI_MakeBox(gp_Pnt((c.x() - p.x()) / 2, (c.y() - p.y()) / 2, c.z() - p.z()),
                                   p.x(), p.y(), p.z() + c.z())
                   .Shape());
  return cut_all(box(s.size), tools);
}

TopoDS_Shape make(const DrilledPlate& s) {
  const Vec3 c = s.size * kMm;
  TopTools_ListOfShape tools;
  for (int i = 0; i < s.rows; ++i) {
    for (int j = 0; j < s.cols; ++j) {
      const double x = c.x() * (j + 0.5) / s.cols;
      const double y = c.y() * (i + 0.5) / s.rows;
      const double d = s.hole_depth * kMm;
      tools.Append(BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x, y, c.z() - d), gp_Dir(0, 0, 1)),
                                            s.hole_radius * kMm, d + c.z())
                       .Shape());
    }
  }
  return cut_all(box(s.size), tools);
}

TopoDS_Shape make(const OpenBox& s) {
  const TopoDS_Shape solid = box(s.size);
  BRep_Builder builder;
  TopoDS_Shell shell;
  builder.MakeShell(shell);
  const double top = s.size.z() * kMm;
  for (TopExp_Explorer e(solid, TopAbs_FACE); e.More(); e.Next()) {
    const TopoDS_Face& f = TopoDS::Face(e.Current());
    GProp_GProps props;
    BRepGProp::SurfaceProperties(f, props);
    if (std::abs(props.CentreOfMass().Z() - top) < 1e-9) continue;  // the top face
    builder.Add(shell, f);
  }
  return shell;
}

TopoDS_Shape make(const BoxWithDegenerateFaces& s) {
  BRep_Builder builder;
  TopoDS_Compound part;
  builder.MakeCompound(part);
  if (s.box) builder.Add(part, box(s.size));
  // Each a "triangle" whose corners lie on one line (the middle one last), in the plane z = 0
  // in front of the box: a closed wire of three edges bounding no area.
  const double x = s.size.x() * kMm;
  for (int i = 0; i < s.degenerate; ++i) {
    const double y = -(10.0 + 5.0 * i);
    BRepBuilderAPI_MakePolygon wire(gp_Pnt(0, y, 0), gp_Pnt(x, y, 0), gp_Pnt(x / 2, y, 0),
                                    Standard_True);
    BRepBuilderAPI_MakeFace face(gp_Pln(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), wire.Wire());
    if (!face.IsDone()) throw Error("OpenCASCADE could not build the degenerate face");
    builder.Add(part, face.Face());
  }
  return part;
}

std::string check(const Solid& solid) {
  return std::visit(
      [](const auto& s) -> std::string {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Cylinder>) {
          if (!(s.radius > 0 && s.height > 0)) return "the cylinder needs radius, height > 0";
        } else if constexpr (std::is_same_v<T, BoxWithDegenerateFaces>) {
          if (!(s.size.minCoeff() > 0)) return "the box needs sides > 0";
          if (s.degenerate < 0 || (s.degenerate == 0 && !s.box)) return "there is nothing to write";
        } else {
          if (!(s.size.minCoeff() > 0)) return "the box needs sides > 0";
          if constexpr (std::is_same_v<T, BoxWithBore>) {
            if (!(s.bore_radius > 0 && 2 * s.bore_radius < std::min(s.size.x(), s.size.y())))
              return "the bore must fit inside the box";
          } else if constexpr (std::is_same_v<T, BoxWithPocket>) {
            if (!(s.pocket.minCoeff() > 0 && s.pocket.x() < s.size.x() &&
                  s.pocket.y() < s.size.y() && s.pocket.z() < s.size.z()))
              return "the pocket must fit inside the box";
          } else if constexpr (std::is_same_v<T, DrilledPlate>) {
            if (!(s.rows >= 1 && s.cols >= 1 && s.hole_radius > 0 && s.hole_depth > 0 &&
                  s.hole_depth < s.size.z() && 2 * s.hole_radius * s.cols < s.size.x() &&
                  2 * s.hole_radius * s.rows < s.size.y()))
              return "the holes must fit inside the plate and not touch";
          }
        }
        return {};
      },
      solid);
}

}  // namespace

void write_solid(const Solid& solid, const std::filesystem::path& path, CadFormat format,
                 const std::string& unit) {
  const std::string name = path.string();
  if (const std::string why = check(solid); !why.empty()) throw Error(with_file(name, why));
  if (unit != "MM" && unit != "M" && unit != "IN")
    throw Error(with_file(name, "unit must be MM, M or IN, got '" + unit + "'"));
  silence_opencascade();
  // Written beside the target, then renamed (never a half-written file).
  const std::filesystem::path tmp =
      path.parent_path() / fmt::format(".{}.{}.{}.tmp", path.filename().string(),
                                       static_cast<long>(::getpid()),
                                       std::hash<std::thread::id>{}(std::this_thread::get_id()));
  try {
    const TopoDS_Shape shape = std::visit([](const auto& s) { return make(s); }, solid);
    bool ok = false;
    if (format == CadFormat::kStep) {
      ok = write_step(shape, tmp, unit);
    } else {
      IGESControl_Controller::Init();
      IGESControl_Writer writer(unit.c_str(), 0);  // 0: faces as trimmed surfaces
      ok = writer.AddShape(shape);
      writer.ComputeModel();
      ok = ok && writer.Write(tmp.c_str());
    }
    if (!ok) throw Error("OpenCASCADE could not write the file");
    std::filesystem::rename(tmp, path);
  } catch (const Error& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(with_file(name, e.what()));
  } catch (const Standard_Failure& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(with_file(name, fmt::format("OpenCASCADE failed: {}", e.GetMessageString())));
  } catch (const std::filesystem::filesystem_error& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(with_file(name, e.code().message()));
  }
}

}  // namespace sightline::cad
