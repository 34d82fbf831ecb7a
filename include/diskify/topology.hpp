#pragma once
/// \file topology.hpp
/// Euler characteristic, boundary loops, components and genus of a mesh or of a set of its
/// faces, and the disk test used by every stage.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

/// Counts of the subcomplex spanned by a set of faces (its vertices and edges are those of its
/// faces).
struct Topology {
  std::size_t vertices = 0;
  std::size_t edges = 0;
  std::size_t faces = 0;
  std::size_t boundary_edges = 0;  ///< edges with exactly one face in the set
  std::size_t boundary_loops = 0;  ///< cycles of boundary edges (a pinch vertex joins none)
  std::size_t components = 0;      ///< edge-connected components of the face set
  long euler() const { return long(vertices) - long(edges) + long(faces); }
  /// Topological disk: edge-connected, chi = 1 and some boundary. (chi = 1 alone is not enough:
  /// a disk plus an annulus has chi = 1.) For an edge-connected face set of a manifold mesh
  /// with boundary, chi <= 1 with equality exactly for a disk: splitting each vertex where the
  /// set forms several wedges raises chi, and a connected surface with boundary has chi <= 1.
  bool is_disk() const { return components == 1 && euler() == 1 && boundary_edges > 0; }
};

/// Topology of the whole mesh (isolated vertices are not counted).
Topology topology(const Mesh& mesh);

/// Per connected component of a mesh: faces, chi, boundary loops and genus.
struct ComponentTopology {
  std::vector<int> face_component;  ///< component id per face, ids in order of lowest face
  std::vector<Topology> components;
  /// Orientable genus (2 - chi - loops) / 2 of component c (never negative).
  int genus(std::size_t c) const;
};
ComponentTopology component_topology(const Mesh& mesh);

/// Measures face sets of one mesh in time linear in the set's size: the per-face and
/// per-vertex scratch marks are allocated once and reset by an epoch counter.
class FaceSetTopology {
 public:
  explicit FaceSetTopology(const Mesh& mesh);
  Topology measure(const int* faces, std::size_t count);
  Topology measure(const std::vector<int>& faces) { return measure(faces.data(), faces.size()); }
  /// measure(faces).is_disk(), without counting boundary loops, and stopping after the first
  /// component if the set has more.
  bool is_disk(const int* faces, std::size_t count);
  bool is_disk(const std::vector<int>& faces) { return is_disk(faces.data(), faces.size()); }
  /// Per edge-connected component of the set, in order of its first face in `faces`: its
  /// counts (a vertex that two components share counts in both), and component[f] = its index
  /// for every face f of the set (component has the mesh's face count).
  std::vector<Topology> components(const int* faces, std::size_t count, int* component);

 private:
  /// Starts a new epoch and marks the set's faces; returns the epoch.
  std::uint32_t mark(const int* faces, std::size_t count);
  /// A new epoch for the vertex marks: vertices count again.
  std::uint32_t next_vertex_epoch();
  /// Flood fill from `seed` across edges of the current set: marks the faces it reaches
  /// visited (and component[f] = id if given), adds their vertices not yet counted in this
  /// vertex epoch, their edges and boundary edges to t; returns the faces reached.
  std::size_t flood(int seed, Topology& t, int* component = nullptr, int id = 0);
  /// Calls add_loop(a face of the loop) once per boundary loop of the current set.
  template <typename Count>
  void count_loops(const int* faces, std::size_t count, Count&& add_loop);

  const Mesh& mesh_;
  std::vector<std::uint32_t> face_mark_, vertex_mark_, halfedge_mark_, visit_mark_;
  std::uint32_t epoch_ = 0, vertex_epoch_ = 0;
  std::vector<int> stack_;
};

/// Regions of `labels` (ids 0..k-1, one per face) that are not disks, ascending.
std::vector<int> non_disk_regions(const Mesh& mesh, const std::vector<int>& labels, int k);

}  // namespace diskify
