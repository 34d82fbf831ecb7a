#pragma once
// Shared by parameterize and pack: the faces of each region, grouped in one counting sort.

#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/mesh.hpp"

namespace diskify::detail {

/// Faces of region r are faces[start[r] .. start[r + 1]).
struct FacesByRegion {
  std::vector<int> start;
  std::vector<int> faces;
  int regions() const { return static_cast<int>(start.size()) - 1; }
};

/// Counting sort of the faces by region id. Ids must be 0..k-1 with every id used.
inline FacesByRegion group_faces_by_region(const Mesh& mesh, const OpenMesh::FProp<int>& region) {
  const int nf = static_cast<int>(mesh.n_faces());
  int max_id = -1;
  for (int f = 0; f < nf; ++f) {
    const int r = region[OpenMesh::FaceHandle(f)];
    if (r < 0)
      throw Error(ErrorCode::invalid_input,
                  "face " + std::to_string(f) + " has no region (id " + std::to_string(r) + ")");
    if (r >= nf)
      throw Error(ErrorCode::invalid_input, "region id " + std::to_string(r) + " of face " +
                                                std::to_string(f) +
                                                " is not below the face count " +
                                                std::to_string(nf) + " (ids must be 0..k-1)");
    if (r > max_id) max_id = r;
  }
  FacesByRegion g;
  g.start.assign(static_cast<std::size_t>(max_id) + 2, 0);
  for (int f = 0; f < nf; ++f) ++g.start[region[OpenMesh::FaceHandle(f)] + 1];
  for (int r = 0; r <= max_id; ++r) {
    if (g.start[r + 1] == 0)
      throw Error(ErrorCode::invalid_input, "region id " + std::to_string(r) +
                                                " has no faces (ids must be 0..k-1, all used)");
    g.start[r + 1] += g.start[r];
  }
  g.faces.resize(static_cast<std::size_t>(nf));
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (int f = 0; f < nf; ++f) g.faces[fill[region[OpenMesh::FaceHandle(f)]]++] = f;
  return g;
}

}  // namespace diskify::detail
