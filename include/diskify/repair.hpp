#pragma once
/// \file repair.hpp
/// Polygon soup -> manifold, consistently oriented triangle mesh (paper appendix D.1).
/// Nothing is changed silently: every repair is counted in RepairReport, and the mesh keeps
/// maps back to the input (vertex_origin, face_origin).

#include <cstddef>
#include <vector>

#include "diskify/io.hpp"
#include "diskify/mesh.hpp"

namespace diskify {

struct RepairReport {
  std::size_t input_vertices = 0;
  std::size_t input_faces = 0;
  std::size_t polygons_triangulated = 0;  ///< input faces of degree > 3, fan-triangulated
  std::size_t triangles = 0;              ///< faces of the repaired mesh
  /// Fan triangles (v0, v_{i+1}, v_{i+2}) with a repeated corner (`f a b c c` gives one), not
  /// in the mesh: they have no area and no orientation. Their face's other triangles are kept;
  /// the output files still hold them, each corner on a UV of its vertex in a chart.
  std::size_t dropped_degenerate_fan_triangles = 0;
  /// Faces without a fan triangle of three distinct corners (`f a b a`; skipped whole; their
  /// fan triangles are counted in dropped_degenerate_fan_triangles too).
  std::size_t skipped_repeated_index_faces = 0;
  std::size_t skipped_small_faces = 0;  ///< faces with fewer than 3 corners (skipped)
  std::size_t nonmanifold_edges = 0;    ///< edges with > 2 faces, split into boundary edges
  /// Edges with exactly two faces whose windings disagree in the input (the orientation is
  /// propagated across them: see reoriented_faces and nonorientable_edges).
  std::size_t misoriented_edges = 0;
  /// Mesh triangles whose winding repair reversed: per connected component (through edges with
  /// two faces), the side with fewer triangles. The mesh face is (v0, v_{i+2}, v_{i+1}).
  std::size_t reoriented_faces = 0;
  /// Misoriented edges no orientation can fix (the surface is non-orientable there, e.g. the
  /// Moebius band's seam), split into boundary edges.
  std::size_t nonorientable_edges = 0;
  std::size_t split_vertices = 0;     ///< extra vertex copies made to separate fans
  std::size_t isolated_vertices = 0;  ///< input vertices in no mesh triangle (kept in output)
  std::size_t degenerate_faces = 0;   ///< zero-area triangles (kept: they still get UVs)
  std::size_t isolated_faces = 0;     ///< triangles OpenMesh could not link (given own vertices)
  std::size_t components = 0;         ///< edge-connected components of the repaired mesh
};

struct RepairResult {
  Mesh mesh;  ///< with vertex_origin and face_origin set for every element
  /// Per input face, the mesh face index of its first kept fan triangle, or -1 if the face was
  /// skipped. The kept fan triangles of one input face (those with three distinct corners) are
  /// consecutive mesh faces, in fan order.
  std::vector<int> first_triangle;
  RepairReport report;
};

/// Builds the manifold triangle mesh. Fan triangle i of a polygon (v0..vn-1) is (v0, vi+1, vi+2).
/// Each mesh face keeps the input winding, except the reoriented ones (report.reoriented_faces),
/// whose cycle is (v0, vi+2, vi+1). Throws diskify::Error(invalid_input) if no face survives.
RepairResult repair(const Soup& soup);

/// Same, into `result` (cleared first). OpenMesh meshes have no move assignment, so
/// `x = repair(soup)` copies the mesh, and the copy has no spare capacity: the first element a
/// later stage adds (the cut's new edges) then reallocates every property array. Filling an
/// existing RepairResult in place avoids both.
void repair(const Soup& soup, RepairResult& result);

}  // namespace diskify
