// The only translation unit that includes VTK.
#include <vtkCellArray.h>
#include <vtkDecimatePro.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>

#include "sightline/baselines/baselines.hpp"

namespace sightline {

TriangleMesh decimate_pro(const TriangleMesh& mesh, std::size_t target_faces) {
  if (mesh.num_triangles() <= target_faces || target_faces == 0) return mesh;
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(mesh.num_vertices()));
  for (std::size_t i = 0; i < mesh.num_vertices(); ++i) {
    pts->SetPoint(vtkIdType(i), mesh.vertices[i].data());
  }
  vtkNew<vtkCellArray> polys;
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    polys->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> input;
  input->SetPoints(pts);
  input->SetPolys(polys);

  vtkNew<vtkDecimatePro> decimate;
  decimate->SetInputData(input);
  decimate->SetTargetReduction(1.0 - double(target_faces) / double(mesh.num_triangles()));
  decimate->PreserveTopologyOff();  // as in the paper's use: reach the target reduction
  decimate->SplittingOn();
  decimate->BoundaryVertexDeletionOn();
  decimate->SetMaximumError(VTK_DOUBLE_MAX);
  decimate->Update();
  vtkPolyData* out = decimate->GetOutput();

  TriangleMesh result;
  result.vertices.resize(std::size_t(out->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
    double p[3];
    out->GetPoint(i, p);
    result.vertices[std::size_t(i)] = Vec3(p[0], p[1], p[2]);
  }
  vtkCellArray* cells = out->GetPolys();
  vtkNew<vtkIdList> ids;
  cells->InitTraversal();
  while (cells->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) continue;
    std::array<std::uint32_t, 3> t{std::uint32_t(ids->GetId(0)), std::uint32_t(ids->GetId(1)),
                                   std::uint32_t(ids->GetId(2))};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    result.triangles.push_back(t);
    if (result.triangle_area(result.triangles.size() - 1) <= 0.0) result.triangles.pop_back();
  }
  return result;
}

}  // namespace sightline
