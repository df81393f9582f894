// Fallback reader for the formats assimp knows (glTF/GLB, COLLADA, 3DS, FBX, ...). The scene
// graph's transforms are applied (aiProcess_PreTransformVertices); points and lines are dropped.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "mesh/mesh_readers.hpp"

namespace sightline::mesh_detail {

bool assimp_supports(const std::string& extension) {
  const Assimp::Importer importer;
  return importer.IsExtensionSupported(extension);
}

RawMesh read_with_assimp(const std::filesystem::path& path) {
  Assimp::Importer importer;
  // Points and lines are removed rather than kept as separate meshes.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                           aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (scene == nullptr) {
    std::string why = importer.GetErrorString();
    for (char& c : why) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    throw Error("assimp cannot read it: " + why);
  }
  RawMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (am == nullptr || am->mVertices == nullptr) continue;
    const auto base = mesh.vertices.size();
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      std::array<std::uint32_t, 3> t{};
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= am->mNumVertices) {
          throw Error(index_problem("mesh " + std::to_string(m) + " face " + std::to_string(f),
                                    face.mIndices[k], am->mNumVertices));
        }
        t[k] = static_cast<std::uint32_t>(base + face.mIndices[k]);
      }
      mesh.triangles.push_back(t);
    }
  }
  return mesh;
}

}  // namespace sightline::mesh_detail
