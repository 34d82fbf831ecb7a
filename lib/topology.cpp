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
    std::fill(halfedge_mark_.begin(), halfedge_mark_.end(), 0u);
    std::fill(visit_mark_.begin(), visit_mark_.end(), 0u);
    epoch_ = 1;
  }
  for (std::size_t i = 0; i < count; ++i) face_mark_[faces[i]] = epoch_;
  return epoch_;
}

std::uint32_t FaceSetTopology::next_vertex_epoch() {
  if (++vertex_epoch_ == 0) {
    std::fill(vertex_mark_.begin(), vertex_mark_.end(), 0u);
    vertex_epoch_ = 1;
  }
  return vertex_epoch_;
}

std::size_t FaceSetTopology::flood(int seed, Topology& t, int* component, int id) {
  const std::uint32_t e = epoch_, ve = vertex_epoch_;
  std::size_t reached = 1;
  visit_mark_[seed] = e;
  if (component) component[seed] = id;
  stack_.assign(1, seed);
  while (!stack_.empty()) {
    const int f = stack_.back();
    stack_.pop_back();
    OpenMesh::HalfedgeHandle h = mesh_.halfedge_handle(OpenMesh::FaceHandle(f));
    for (int k = 0; k < 3; ++k, h = mesh_.next_halfedge_handle(h)) {
      const int v = mesh_.to_vertex_handle(h).idx();
      if (vertex_mark_[v] != ve) {
        vertex_mark_[v] = ve;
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
        if (component) component[g.idx()] = id;
        stack_.push_back(g.idx());
        ++reached;
      }
    }
  }
  return reached;
}

template <typename Count>
void FaceSetTopology::count_loops(const int* faces, std::size_t count, Count&& add_loop) {
  const std::uint32_t e = epoch_;
  auto is_set_boundary = [&](OpenMesh::HalfedgeHandle h) {
    const OpenMesh::FaceHandle g = mesh_.opposite_face_handle(h);
    return !g.is_valid() || face_mark_[g.idx()] != e;
  };
  // The map "next boundary halfedge of the same wedge" is a permutation of the set's boundary
  // halfedges; each of its cycles is one loop, within one component.
  for (std::size_t i = 0; i < count; ++i) {
    for (auto h0 : mesh_.fh_range(OpenMesh::FaceHandle(faces[i]))) {
      if (!is_set_boundary(h0) || halfedge_mark_[h0.idx()] == e) continue;
      add_loop(faces[i]);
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
}

Topology FaceSetTopology::measure(const int* faces, std::size_t count) {
  const std::uint32_t e = mark(faces, count);
  next_vertex_epoch();  // one vertex count for the whole set
  // Components by flood fill across edges shared by two faces of the set, counting vertices
  // and edges on the way (every edge of the set is met from the faces of one component).
  Topology t;
  t.faces = count;
  for (std::size_t i = 0; i < count; ++i) {
    if (visit_mark_[faces[i]] == e) continue;
    ++t.components;
    flood(faces[i], t);
  }
  count_loops(faces, count, [&](int) { ++t.boundary_loops; });
  return t;
}

std::vector<Topology> FaceSetTopology::components(const int* faces, std::size_t count,
                                                  int* component) {
  const std::uint32_t e = mark(faces, count);
  std::vector<Topology> out;
  for (std::size_t i = 0; i < count; ++i) {
    if (visit_mark_[faces[i]] == e) continue;
    const int id = static_cast<int>(out.size());
    out.emplace_back();
    next_vertex_epoch();  // a vertex two components share counts in each
    out.back().components = 1;
    out.back().faces = flood(faces[i], out.back(), component, id);
  }
  count_loops(faces, count, [&](int f) { ++out[std::size_t(component[f])].boundary_loops; });
  return out;
}

bool FaceSetTopology::is_disk(const int* faces, std::size_t count) {
  if (count == 0) return false;
  mark(faces, count);
  next_vertex_epoch();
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
  std::vector<int> all(mesh.n_faces());
  std::iota(all.begin(), all.end(), 0);
  // Faces in index order: component ids in order of their lowest face.
  result.components =
      FaceSetTopology(mesh).components(all.data(), all.size(), result.face_component.data());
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
