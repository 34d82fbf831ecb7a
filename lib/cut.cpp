#include "diskify/cut.hpp"

#include <algorithm>
#include <chrono>

#include "diskify/error.hpp"
#include "diskify/refine.hpp"
#include "diskify/topology.hpp"
#include "diskify/voronoi.hpp"

namespace diskify {

namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

}  // namespace

CutMeshResult cut_mesh(Mesh& mesh) {
  CutMeshResult result;
  auto cut = edge_cut(mesh);
  auto origin = vertex_origin(mesh);

  // 1. Wedges, on the intact mesh: around each vertex of a cut edge, rotate through its faces
  //    (crossing edge(x) from face(x) via next(opposite(x))) and start a new wedge after every
  //    cut edge. Record (face, wedge vertex) per corner; wedge 0 keeps the vertex.
  std::vector<char> on_cut(mesh.n_vertices(), 0);
  std::vector<EdgeHandle> edges;
  for (auto e : mesh.edges()) {
    if (!cut[e] || mesh.is_boundary(e)) continue;
    edges.push_back(e);
    on_cut[mesh.to_vertex_handle(mesh.halfedge_handle(e, 0)).idx()] = 1;
    on_cut[mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx()] = 1;
  }
  struct Corner {
    FaceHandle face;
    VertexHandle from, to;
  };
  std::vector<Corner> corners;
  const std::size_t n_vertices_before = mesh.n_vertices();
  for (std::size_t vi = 0; vi < n_vertices_before; ++vi) {
    if (!on_cut[vi]) continue;
    const VertexHandle v{static_cast<int>(vi)};
    // Start right after a separating edge: x0 outgoing with face, edge(prev(x0)) separating.
    HalfedgeHandle x0;
    if (mesh.is_boundary(v)) {
      x0 = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(mesh.halfedge_handle(v)));
    } else {
      for (auto x : mesh.voh_range(v))
        if (cut[mesh.edge_handle(mesh.prev_halfedge_handle(x))]) {
          x0 = x;
          break;
        }
    }
    VertexHandle wedge = v;
    HalfedgeHandle x = x0;
    std::size_t guard = 0;
    while (true) {
      if (++guard > mesh.n_halfedges()) throw Error(ErrorCode::internal, "cut: wedge walk");
      corners.push_back({mesh.face_handle(x), v, wedge});
      const EdgeHandle e = mesh.edge_handle(x);
      if (mesh.is_boundary(e)) break;  // reached the mesh boundary: the fan ends
      const HalfedgeHandle next = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(x));
      if (next == x0) break;  // went once around an interior vertex
      if (cut[e]) {
        const Vec3 p = mesh.point(v);  // a copy: new_vertex may reallocate the points
        wedge = mesh.new_vertex(p);
        origin[wedge] = origin[v];
        ++result.new_vertices;
      }
      x = next;
    }
  }

  // 2. Split every cut edge: face(h1) gets a new edge in place of h1; h1 and the new edge's
  //    other halfedge become boundary halfedges. The face keeps its handle and corner order.
  std::vector<HalfedgeHandle> boundary;
  for (EdgeHandle e : edges) {
    const HalfedgeHandle h1 = mesh.halfedge_handle(e, 1);
    const FaceHandle g = mesh.face_handle(h1);
    const HalfedgeHandle prev = mesh.prev_halfedge_handle(h1), next = mesh.next_halfedge_handle(h1);
    const HalfedgeHandle n = mesh.new_edge(mesh.from_vertex_handle(h1), mesh.to_vertex_handle(h1));
    mesh.set_face_handle(n, g);
    // The corner's own data (halfedge_uv, if any) moves with it. copy_all_properties skips
    // every property named "h:..." unless told to copy built-ins, and Diskify's are so named.
    mesh.copy_all_properties(h1, n, true);
    mesh.set_next_halfedge_handle(prev, n);
    mesh.set_next_halfedge_handle(n, next);
    if (mesh.halfedge_handle(g) == h1) mesh.set_halfedge_handle(g, n);
    mesh.set_face_handle(h1, FaceHandle());
    cut[mesh.edge_handle(n)] = true;
    boundary.push_back(h1);
    boundary.push_back(mesh.opposite_halfedge_handle(n));
    ++result.cut_edges;
  }

  // 3. Give each corner its wedge's vertex: the face's halfedge into the old vertex, and the
  //    opposite of the face's halfedge out of it (interior or the new boundary halfedge).
  for (const Corner& c : corners) {
    if (c.to == c.from) continue;
    for (auto h : mesh.fh_range(c.face)) {
      // (a neighbour in the same wedge may have re-pointed this halfedge already)
      if (mesh.to_vertex_handle(h) != c.from && mesh.to_vertex_handle(h) != c.to) continue;
      mesh.set_vertex_handle(h, c.to);
      mesh.set_vertex_handle(mesh.opposite_halfedge_handle(mesh.next_halfedge_handle(h)), c.to);
      break;
    }
  }

  // 4. Link boundary halfedges into cut vertices (new and old boundary) to the next boundary
  //    halfedge of the same wedge, and point each such vertex at an outgoing boundary halfedge.
  std::vector<char> touched(mesh.n_vertices(), 0);
  for (std::size_t vi = 0; vi < n_vertices_before; ++vi) touched[vi] = on_cut[vi];
  for (std::size_t vi = n_vertices_before; vi < mesh.n_vertices(); ++vi) touched[vi] = 1;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h) || !touched[mesh.to_vertex_handle(h).idx()]) continue;
    HalfedgeHandle x = mesh.opposite_halfedge_handle(h);
    std::size_t guard = 0;
    while (true) {
      if (++guard > mesh.n_halfedges()) throw Error(ErrorCode::internal, "cut: boundary link");
      const HalfedgeHandle y = mesh.opposite_halfedge_handle(mesh.prev_halfedge_handle(x));
      if (mesh.is_boundary(y)) {
        mesh.set_next_halfedge_handle(h, y);
        mesh.set_halfedge_handle(mesh.to_vertex_handle(h), y);
        break;
      }
      x = y;
    }
  }
  return result;
}

ComponentTopology validate_disks(const Mesh& mesh) {
  for (auto h : mesh.halfedges()) {
    const auto n = mesh.next_halfedge_handle(h);
    if (mesh.prev_halfedge_handle(n) != h || mesh.from_vertex_handle(n) != mesh.to_vertex_handle(h))
      throw Error(ErrorCode::topology,
                  "cut: broken halfedge links at halfedge " + std::to_string(h.idx()));
  }
  for (auto v : mesh.vertices())
    if (!mesh.is_isolated(v) && !mesh.is_manifold(v))
      throw Error(ErrorCode::topology,
                  "cut: vertex " + std::to_string(v.idx()) + " is not manifold");
  const ComponentTopology ct = component_topology(mesh);
  for (std::size_t c = 0; c < ct.components.size(); ++c) {
    const Topology& t = ct.components[c];
    if (!t.is_disk() || t.boundary_loops != 1)
      throw Error(ErrorCode::topology, "cut: component " + std::to_string(c) +
                                           " is not a disk (chi " + std::to_string(t.euler()) +
                                           ", " + std::to_string(t.boundary_loops) +
                                           " boundary loops)");
  }
  return ct;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

CutResult cut_to_disk(Mesh& mesh, const CutOptions& options) {
  CutResult result;
  DualGraph dual;
  SegmentOptions segment_options = options.segment;
  segment_options.refine = true;  // Theorem 1 needs disks
  result.segmentation = segment(mesh, segment_options, &dual);
  result.seconds = result.segmentation.seconds;
  auto t0 = std::chrono::steady_clock::now();
  if (options.segment.progress) options.segment.progress("cut_prepare");

  auto region = face_region(mesh);
  std::vector<int> labels(mesh.n_faces());
  for (auto f : mesh.faces()) labels[f.idx()] = region[f];
  const ComponentTopology ct = component_topology(mesh);
  const std::size_t nc = ct.components.size();
  // Disk components need no cut: one region each. Others need >= 3 regions (Theorem 1).
  std::vector<char> needs_cut(nc, 0);
  const std::vector<char> short_boundary =
      short_boundary_components(mesh, ct.face_component, nc, options.graph.min_roundness);
  for (std::size_t c = 0; c < nc; ++c)
    needs_cut[c] = !ct.components[c].is_disk() || short_boundary[c];
  {
    std::vector<int> disk_label(nc, -1);
    for (std::size_t f = 0; f < labels.size(); ++f) {
      const int c = ct.face_component[f];
      if (needs_cut[c]) continue;
      if (disk_label[c] < 0) disk_label[c] = labels[f];
      labels[f] = disk_label[c];
    }
    compact_labels(labels);
  }
  std::vector<int> forced_cut;  // edges cut directly (closed components too small to split)
  for (int round = 0;; ++round) {
    int k = 0;
    for (int l : labels) k = std::max(k, l + 1);
    std::vector<std::vector<int>> regions_of(nc);
    std::vector<int> size(std::size_t(k), 0);
    for (std::size_t f = 0; f < labels.size(); ++f) {
      auto& list = regions_of[ct.face_component[f]];
      if (size[labels[f]]++ == 0) list.push_back(labels[f]);
    }
    bool changed = false;
    for (std::size_t c = 0; c < nc; ++c) {
      if (!needs_cut[c] || regions_of[c].size() >= 3) continue;
      const int largest = *std::max_element(
          regions_of[c].begin(), regions_of[c].end(),
          [&](int a, int b) { return size[a] != size[b] ? size[a] < size[b] : a > b; });
      if (size[largest] < 2) {
        // Two faces glued along their three edges (a "pillow"): cutting two edges of one face
        // opens it into a disk with four boundary corners.
        if (ct.components[c].faces != 2)
          throw Error(ErrorCode::internal, "cut: cannot split a closed component further");
        needs_cut[c] = 0;
        for (std::size_t f = 0; f < labels.size(); ++f)
          if (ct.face_component[f] == int(c)) {
            auto h = mesh.halfedge_handle(FaceHandle(int(f)));
            forced_cut.push_back(mesh.edge_handle(h).idx());
            forced_cut.push_back(mesh.edge_handle(mesh.next_halfedge_handle(h)).idx());
            break;
          }
        continue;
      }
      std::vector<int> faces;
      for (std::size_t f = 0; f < labels.size(); ++f)
        if (labels[f] == largest) faces.push_back(int(f));
      FpsVoronoi fps(dual);
      std::vector<int> cell;
      const VoronoiResult vr =
          fps.partition(faces, 3, options.segment.seed + std::uint64_t(round), cell);
      for (std::size_t i = 0; i < faces.size(); ++i)
        if (cell[i] > 0) labels[faces[i]] = k + cell[i] - 1;
      k += vr.cells - 1;
      RefineOptions ro;
      ro.samples = options.segment.refine_samples;
      ro.seed = options.segment.seed + std::uint64_t(round);
      refine_to_disks(mesh, dual, labels, ro);
      ++result.extra_splits;
      changed = true;
      break;  // recount regions
    }
    if (!changed) break;
  }
  // Components excluded from the graph (disks, pillows) keep one region; the graph sees no
  // boundary between their faces.
  result.seconds.emplace_back("cut_prepare", seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  if (options.segment.progress) options.segment.progress("cut_graph");
  result.graph = compute_cut_graph(mesh, labels, options.graph, &ct);
  result.seconds.emplace_back("cut_graph", seconds_since(t0));

  t0 = std::chrono::steady_clock::now();
  if (options.segment.progress) options.segment.progress("cut");
  auto cut = edge_cut(mesh);
  for (auto e : mesh.edges()) cut[e] = false;
  for (int e : result.graph.cut_edges) cut[EdgeHandle(e)] = true;
  for (int e : forced_cut) {
    if (!cut[EdgeHandle(e)]) result.graph.cut_length += mesh.calc_edge_length(EdgeHandle(e));
    cut[EdgeHandle(e)] = true;
  }
  result.cut = cut_mesh(mesh);
  result.seconds.emplace_back("cut", seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  if (options.segment.progress) options.segment.progress("validate");
  const ComponentTopology after = validate_disks(mesh);
  result.components = after.components.size();
  for (auto f : mesh.faces()) {
    region[f] = after.face_component[f.idx()];
    result.area += mesh.calc_face_area(f);
  }
  result.seconds.emplace_back("validate", seconds_since(t0));
  return result;
}

}  // namespace diskify
