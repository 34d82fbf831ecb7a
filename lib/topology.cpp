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

Topology FaceSetTopology::measure(const int* faces, std::size_t count) {
  if (++epoch_ == 0) {  // wrapped: clear every mark once
    std::fill(face_mark_.begin(), face_mark_.end(), 0u);
    std::fill(vertex_mark_.begin(), vertex_mark_.end(), 0u);
    std::fill(halfedge_mark_.begin(), halfedge_mark_.end(), 0u);
    std::fill(visit_mark_.begin(), visit_mark_.end(), 0u);
    epoch_ = 1;
  }
  const std::uint32_t e = epoch_;
  for (std::size_t i = 0; i < count; ++i) face_mark_[faces[i]] = e;
  auto in_set = [&](OpenMesh::FaceHandle f) { return f.is_valid() && face_mark_[f.idx()] == e; };
  auto is_set_boundary = [&](OpenMesh::HalfedgeHandle h) {
    return !in_set(mesh_.opposite_face_handle(h));
  };

  Topology t;
  t.faces = count;
  for (std::size_t i = 0; i < count; ++i) {
    const OpenMesh::FaceHandle f(faces[i]);
    for (auto h : mesh_.fh_range(f)) {
      const int v = mesh_.to_vertex_handle(h).idx();
      if (vertex_mark_[v] != e) {
        vertex_mark_[v] = e;
        ++t.vertices;
      }
      const OpenMesh::FaceHandle g = mesh_.opposite_face_handle(h);
      if (!in_set(g)) {
        ++t.edges;
        ++t.boundary_edges;
      } else if (g.idx() > f.idx()) {
        ++t.edges;
      }
    }
  }
  // Components: flood fill across edges shared by two faces of the set.
  for (std::size_t i = 0; i < count; ++i) {
    if (visit_mark_[faces[i]] == e) continue;
    ++t.components;
    visit_mark_[faces[i]] = e;
    stack_.assign(1, faces[i]);
    while (!stack_.empty()) {
      const OpenMesh::FaceHandle f(stack_.back());
      stack_.pop_back();
      for (auto h : mesh_.fh_range(f)) {
        const OpenMesh::FaceHandle g = mesh_.opposite_face_handle(h);
        if (in_set(g) && visit_mark_[g.idx()] != e) {
          visit_mark_[g.idx()] = e;
          stack_.push_back(g.idx());
        }
      }
    }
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
    if (!measure.measure(members[r]).is_disk()) bad.push_back(r);
  return bad;
}

}  // namespace diskify
