#include "diskify/topology.hpp"

#include <algorithm>
#include <numeric>

namespace diskify {

FaceSetTopology::FaceSetTopology(const Mesh& mesh)
    : mesh_(mesh),
      face_mark_(mesh.n_faces(), 0),
      vertex_mark_(mesh.n_vertices(), 0),
      halfedge_mark_(mesh.n_halfedges(), 0),
      visit_mark_(mesh.n_faces(), 0) {}

std::uint32_t FaceSetTopology::mark(const int* faces, std::size_t count) {
  if (++epoch_ == 0) {  // wrapped: clear every mark once
    std::fill(face_mark_.begin(), face_mark_.end(), 0u);
    std::fill(vertex_mark_.begin(), vertex_mark_.end(), 0u);
    std::fill(halfedge_mark_.begin(), halfedge_mark_.end(), 0u);
    std::fill(visit_mark_.begin(), visit_mark_.end(), 0u);
    epoch_ = 1;
  }
  for (std::size_t i = 0; i < count; ++i) face_mark_[faces[i]] = epoch_;
  return epoch_;
}

std::size_t FaceSetTopology::flood(int seed, Topology& t) {
  const std::uint32_t e = epoch_;
  std::size_t reached = 1;
  visit_mark_[seed] = e;
  stack_.assign(1, seed);
  while (!stack_.empty()) {
    const int f = stack_.back();
    stack_.pop_back();
    OpenMesh::HalfedgeHandle h = mesh_.halfedge_handle(OpenMesh::FaceHandle(f));
    for (int k = 0; k < 3; ++k, h = mesh_.next_halfedge_handle(h)) {
      const int v = mesh_.to_vertex_handle(h).idx();
      if (vertex_mark_[v] != e) {
        vertex_mark_[v] = e;
        ++t.vertices;
      }
      const OpenMesh::FaceHandle g = mesh_.opposite_face_handle(h);
      if (!g.is_valid() || face_mark_[g.idx()] != e) {
        ++t.edges;
        ++t.boundary_edges;
        continue;
      }
      if (g.idx() > f) ++t.edges;
      if (visit_mark_[g.idx()] != e) {
        visit_mark_[g.idx()] = e;
        stack_.push_back(g.idx());
        ++reached;
      }
    }
  }
  return reached;
}

Topology FaceSetTopology::measure(const int* faces, std::size_t count) {
  const std::uint32_t e = mark(faces, count);
  auto is_set_boundary = [&](OpenMesh::HalfedgeHandle h) {
    const OpenMesh::FaceHandle g = mesh_.opposite_face_handle(h);
    return !g.is_valid() || face_mark_[g.idx()] != e;
  };
  // Components by flood fill across edges shared by two faces of the set, counting each
  // component's vertices and edges (every vertex and edge of the set is in exactly one).
  Topology t;
  t.faces = count;
  for (std::size_t i = 0; i < count; ++i) {
    if (visit_mark_[faces[i]] == e) continue;
    ++t.components;
    flood(faces[i], t);
  }
  // Boundary loops: the map "next boundary halfedge of the same wedge" is a permutation of the
  // set's boundary halfedges; count its cycles.
  for (std::size_t i = 0; i < count; ++i) {
    for (auto h0 : mesh_.fh_range(OpenMesh::FaceHandle(faces[i]))) {
      if (!is_set_boundary(h0) || halfedge_mark_[h0.idx()] == e) continue;
      ++t.boundary_loops;
      OpenMesh::HalfedgeHandle h = h0;
      do {
        halfedge_mark_[h.idx()] = e;
        OpenMesh::HalfedgeHandle n = mesh_.next_halfedge_handle(h);
        while (!is_set_boundary(n))
          n = mesh_.next_halfedge_handle(mesh_.opposite_halfedge_handle(n));
        h = n;
      } while (h != h0);
    }
  }
  return t;
}

bool FaceSetTopology::is_disk(const int* faces, std::size_t count) {
  if (count == 0) return false;
  mark(faces, count);
  Topology t;
  t.faces = count;
  t.components = 1;
  // Edge-connected: one flood fill reaches every face (else stop: not a disk).
  if (flood(faces[0], t) != count) return false;
  return t.is_disk();
}

Topology topology(const Mesh& mesh) {
  std::vector<int> all(mesh.n_faces());
  std::iota(all.begin(), all.end(), 0);
  return FaceSetTopology(mesh).measure(all);
}

int ComponentTopology::genus(std::size_t c) const {
  const long g2 = 2 - components[c].euler() - long(components[c].boundary_loops);
  return g2 > 0 ? int(g2 / 2) : 0;
}

ComponentTopology component_topology(const Mesh& mesh) {
  ComponentTopology result;
  result.face_component.assign(mesh.n_faces(), -1);
  std::vector<std::vector<int>> members;
  std::vector<int> stack;
  for (int f0 = 0; f0 < int(mesh.n_faces()); ++f0) {
    if (result.face_component[f0] >= 0) continue;
    const int c = int(members.size());
    members.emplace_back();
    result.face_component[f0] = c;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      members[c].push_back(f);
      for (auto g : mesh.ff_range(OpenMesh::FaceHandle(f))) {
        if (result.face_component[g.idx()] < 0) {
          result.face_component[g.idx()] = c;
          stack.push_back(g.idx());
        }
      }
    }
  }
  FaceSetTopology measure(mesh);
  for (auto& m : members) result.components.push_back(measure.measure(m));
  return result;
}

std::vector<int> non_disk_regions(const Mesh& mesh, const std::vector<int>& labels, int k) {
  std::vector<std::vector<int>> members(std::size_t(std::max(k, 0)));
  for (std::size_t f = 0; f < labels.size(); ++f) members[labels[f]].push_back(int(f));
  FaceSetTopology measure(mesh);
  std::vector<int> bad;
  for (int r = 0; r < k; ++r)
    if (!measure.is_disk(members[r])) bad.push_back(r);
  return bad;
}

}  // namespace diskify
