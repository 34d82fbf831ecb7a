#pragma once
/// \file cut.hpp
/// Executing a cut in place (splitting halfedges, one vertex copy per wedge), and the whole
/// "cut to one disk per component" branch of the pipeline.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "diskify/cut_graph.hpp"
#include "diskify/mesh.hpp"
#include "diskify/segment.hpp"
#include "diskify/topology.hpp"

namespace diskify {

struct CutMeshResult {
  std::size_t cut_edges = 0;     ///< edges split (each became two boundary edges)
  std::size_t new_vertices = 0;  ///< vertex copies made (one per extra wedge)
};

/// Splits the mesh along every edge with edge_cut(mesh) set, in place: the second face of each
/// cut edge gets a new edge (so both become boundary edges), and a vertex whose fan the cut
/// divides into w wedges gets w - 1 copies (vertex_origin copied, so every new vertex maps to an
/// input vertex at the same position). Face handles and each face's corner order are kept, and a
/// corner's new halfedge takes the old one's properties (so halfedge_uv survives a slit); cut
/// edges may form cycles and touch the mesh boundary. Mesh-boundary edges are ignored.
CutMeshResult cut_mesh(Mesh& mesh);

/// Throws Error(topology) unless every edge-connected component of the mesh is a disk (chi = 1,
/// exactly one boundary loop), every vertex is manifold and the halfedge links are consistent.
/// Returns the components it measured.
ComponentTopology validate_disks(const Mesh& mesh);

struct CutOptions {
  SegmentOptions segment;  ///< the disk segmentation the cut is built from (merge included)
  CutGraphOptions graph;
};

struct CutResult {
  SegmentResult segmentation;
  std::size_t extra_splits = 0;  ///< regions split so that each non-disk component has >= 3
  CutGraphResult graph;
  CutMeshResult cut;
  std::size_t components = 0;  ///< = disks after the cut
  double area = 0.0;           ///< total 3D area (for normalizing lengths)
  /// Segmentation stages, then cut_prepare (disk components, extra splits), cut_graph
  /// (multigraph, spanning tree, pruning), cut (execution) and validate.
  std::vector<std::pair<std::string, double>> seconds;
};

/// Segments the mesh into disks, builds the cut (Algorithm 3) and executes it: afterwards every
/// component is one disk, face_region(mesh) holds the component id per face, and edge_cut(mesh)
/// flags the cut edges. A component that is already a disk is not cut; a non-disk component
/// with fewer than 3 regions gets its largest region split further first (Theorem 1 needs 3).
/// Never returns an invalid cut: the result is validated (validate_disks).
CutResult cut_to_disk(Mesh& mesh, const CutOptions& options = {});

}  // namespace diskify
