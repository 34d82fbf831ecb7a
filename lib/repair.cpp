// Polygon soup -> manifold, consistently oriented triangle mesh.
//
// The construction is total: it never fails on a soup with at least one usable triangle.
//  1. Faces are fan-triangulated (v0, v_{i+1}, v_{i+2}). A fan triangle with a repeated corner
//     has no area and no orientation: it is dropped (counted), its face's other triangles are
//     kept. Faces with < 3 corners, or whose fan triangles all repeat a corner, are skipped.
//     Mesh face i is triangle i.
//  2. Directed halfedges are grouped by undirected edge (one sort). The orientation: the edges
//     with exactly two halfedges tell, per pair of triangles, whether the file's windings agree;
//     if some disagree, a breadth-first search over the patches of agreeing triangles reorients
//     the minority of each connected component, and only the edges that no orientation can
//     satisfy (a non-orientable surface) stay misoriented. In the (re)oriented winding, two
//     halfedges are glued iff they run in opposite directions (one pass over the groups for a
//     well-oriented file, two otherwise). A group of exactly two same-direction halfedges is
//     left unglued. A group of > 2 halfedges is a non-manifold edge: we glue greedily and
//     deterministically -- repeatedly take the lowest-numbered unglued halfedge
//     (3 * triangle + slot) and glue it to the lowest-numbered unglued one running the other
//     way, if any. For three halfedges this is the single pair (lowest halfedge, lowest opposite
//     one); for four or more, e.g. two closed sheets touching along an edge, each sheet can keep
//     its own seam. Everything left over becomes boundary.
//  3. The corners (triangle, slot) of one input vertex are joined across glued edges
//     (union-find). Each corner has at most two glued edges at its vertex, so every class is a
//     fan (a path or a cycle of triangles) and becomes one mesh vertex.
//  4. Mesh vertices are created by (input vertex, smallest corner id), then the triangles are
//     added in order, a reoriented one as (v0, v2, v1). Should OpenMesh refuse a triangle (the
//     fans of step 3 can still make two triangles claim the same directed edge, e.g. next to a
//     face folded back onto its neighbour: 6 triangles in the 28 shared meshes), the triangle
//     is detached -- its glued edges are unglued, which gives it three vertices of its own --
//     and the mesh is rebuilt from scratch, so mesh face index == triangle index always holds.
//     Each round detaches at least one more triangle, so this terminates (in one extra round on
//     every shared mesh).
//  5. The result is verified (every face present, every vertex manifold and used) and counted.

// OpenMesh's VectorT default constructor leaves its values uninitialised, and GCC 12 at -O2
// may then warn inside OpenMesh::PropertyT<VectorT<double, N>>::push_back (instantiated by
// any use of the mesh), reporting a libstdc++ header line, depending on inlining. A false
// positive (the value is overwritten before use), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "diskify/repair.hpp"

#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "detail/streams.hpp"
#include "detail/union_find.hpp"
#include "diskify/error.hpp"

namespace diskify {
namespace {

using detail::UnionFind;

/// Keeps OpenMesh's diagnostics ("complex edge" from a refused add_face) off stderr while alive,
/// by swapping std::cerr's buffer (omerr forwards to std::cerr). Swapping the buffer, rather
/// than re-connecting omerr, avoids a leak in OpenMesh's mostream::disconnect. Holds
/// detail::standard_streams_mutex() while alive, so threads repair meshes at once safely.
class QuietOpenMesh {
 public:
  QuietOpenMesh() : old_(std::cerr.rdbuf(sink_.rdbuf())) {}
  ~QuietOpenMesh() {
    omerr().flush();
    std::cerr.rdbuf(old_);
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  std::lock_guard<std::mutex> lock_{detail::standard_streams_mutex()};  // first in, last out
  std::ostringstream sink_;
  std::streambuf* old_;
};

}  // namespace

RepairResult repair(const Soup& soup) {
  RepairResult result;
  repair(soup, result);
  return result;
}

void repair(const Soup& soup, RepairResult& result) {
  result = RepairResult();
  RepairReport& rep = result.report;
  const std::size_t n_in_vertices = soup.n_vertices(), n_in_faces = soup.n_faces();
  rep.input_vertices = n_in_vertices;
  rep.input_faces = n_in_faces;
  result.first_triangle.assign(n_in_faces, -1);

  // 1. Triangles: the fan triangles with three distinct corners.
  std::vector<std::array<int, 3>> tris;
  std::vector<int> tri_face;
  tris.reserve(soup.face_indices.size() / 3 + 1);
  tri_face.reserve(tris.capacity());
  for (std::size_t f = 0; f < n_in_faces; ++f) {
    const int d = soup.degree(f);
    const int* idx = soup.face(f);
    for (int k = 0; k < d; ++k)
      if (idx[k] < 0 || static_cast<std::size_t>(idx[k]) >= n_in_vertices)
        throw Error(ErrorCode::invalid_input, "repair: face " + std::to_string(f) +
                                                  " references vertex " + std::to_string(idx[k]) +
                                                  " but the soup has " +
                                                  std::to_string(n_in_vertices) + " vertices");
    if (d < 3) {
      ++rep.skipped_small_faces;
      continue;
    }
    const std::size_t first = tris.size();
    for (int i = 0; i + 2 < d; ++i) {
      const int a = idx[0], b = idx[i + 1], c = idx[i + 2];
      if (a == b || b == c || c == a) {
        ++rep.dropped_degenerate_fan_triangles;
        continue;
      }
      tris.push_back({a, b, c});
      tri_face.push_back(static_cast<int>(f));
    }
    if (tris.size() == first) {
      ++rep.skipped_repeated_index_faces;
      continue;
    }
    if (d > 3) ++rep.polygons_triangulated;
    result.first_triangle[f] = static_cast<int>(first);
  }
  if (tris.empty())
    throw Error(ErrorCode::invalid_input,
                "no usable faces: all " + std::to_string(n_in_faces) +
                    " input faces were skipped (" + std::to_string(rep.skipped_small_faces) +
                    " with fewer than 3 corners, " +
                    std::to_string(rep.skipped_repeated_index_faces) +
                    " without a fan triangle of three distinct vertices)");
  if (tris.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3))
    throw Error(ErrorCode::invalid_input,
                "repair: too many triangles (" + std::to_string(tris.size()) + ")");
  const int n_tris = static_cast<int>(tris.size());
  const int n_he = 3 * n_tris;
  rep.triangles = tris.size();

  // 2. Halfedge h = 3 t + k runs tris[t][k] -> tris[t][(k + 1) % 3] (the file's winding). One
  // sort groups the halfedges by undirected edge; the groups are walked twice.
  auto from = [&](int h) { return tris[h / 3][h % 3]; };
  auto to = [&](int h) { return tris[h / 3][(h % 3 + 1) % 3]; };
  auto forward = [&](int h) { return from(h) < to(h); };
  struct Key {
    int lo, hi, he;
  };
  std::vector<Key> keys(n_he);
  for (int h = 0; h < n_he; ++h) {
    const int a = from(h), b = to(h);
    keys[h] = {std::min(a, b), std::max(a, b), h};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.he < y.he;
  });
  auto group_end = [&](std::size_t i) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
    return j;
  };

  // 2a. Glue halfedges: two halfedges are glued iff they run in opposite directions in the
  // winding `runs_forward` tells (from the lower to the higher input vertex, or back). A group of
  // exactly two same-direction halfedges is left unglued; a group of > 2 halfedges is a
  // non-manifold edge, glued greedily and deterministically (see the top of the file). Returns
  // the number of two-halfedge groups left unglued, and lists their triangles in `same_way`.
  std::vector<int> mate(n_he);
  auto glue = [&](auto&& runs_forward, std::vector<std::pair<int, int>>* same_way) {
    std::fill(mate.begin(), mate.end(), -1);
    std::size_t unglued = 0;
    rep.nonmanifold_edges = 0;
    for (std::size_t i = 0; i < keys.size();) {
      const std::size_t j = group_end(i);
      const std::size_t n = j - i;
      if (n == 2) {
        const int a = keys[i].he, b = keys[i + 1].he;
        if (runs_forward(a) != runs_forward(b)) {
          mate[a] = b;
          mate[b] = a;
        } else {
          ++unglued;
          if (same_way) same_way->emplace_back(a / 3, b / 3);
        }
      } else if (n > 2) {
        // Greedy "lowest unglued halfedge with the lowest unglued opposite one" is the same as
        // zipping the forward and the backward halfedges, each in increasing order: O(n).
        ++rep.nonmanifold_edges;
        std::size_t f = i, b = i;
        for (;;) {
          while (f < j && !runs_forward(keys[f].he)) ++f;
          while (b < j && runs_forward(keys[b].he)) ++b;
          if (f == j || b == j) break;
          mate[keys[f].he] = keys[b].he;
          mate[keys[b].he] = keys[f].he;
          ++f;
          ++b;
        }
      }
      i = j;
    }
    return unglued;
  };
  // In the file's winding first: for a well-oriented file this is the only pass.
  std::vector<std::pair<int, int>> misoriented;  // the two triangles of each misoriented edge
  rep.misoriented_edges = glue(forward, &misoriented);
  rep.nonorientable_edges = rep.misoriented_edges;

  // 2b. Orientation. Only edges with exactly two halfedges carry it (at a non-manifold edge the
  // pairing itself is a guess). Patches: triangles joined through such edges whose halfedges run
  // in opposite directions, i.e. where the file's windings already agree. Patches joined by a
  // misoriented edge (both halfedges the same way) must have opposite windings: a breadth-first
  // search over the patch graph (patches and their neighbours in index order) gives every patch
  // a side, and per connected component the side with fewer triangles is reoriented (a tie keeps
  // the side of the component's lowest-numbered triangle), so a file that is mostly right keeps
  // its winding. A misoriented edge inside one patch, or between two patches the search put on
  // the same side, closes an orientation-reversing loop: the component is not orientable and
  // that edge stays split (the Moebius band's seam, as before). Then the halfedges are glued
  // again, in the reoriented winding.
  std::vector<char> flip(n_tris, 0);
  if (!misoriented.empty()) {
    UnionFind patches(n_tris);
    for (std::size_t i = 0; i < keys.size();) {
      const std::size_t j = group_end(i);
      if (j - i == 2 && forward(keys[i].he) != forward(keys[i + 1].he))
        patches.unite(keys[i].he / 3, keys[i + 1].he / 3);
      i = j;
    }
    // Patch ids in order of each patch's lowest triangle (the union-find root).
    std::vector<int> patch_of(n_tris);
    std::vector<int> patch_size;
    for (int t = 0; t < n_tris; ++t) {
      const int root = patches.find(t);
      if (root == t) {
        patch_of[t] = static_cast<int>(patch_size.size());
        patch_size.push_back(0);
      } else {
        patch_of[t] = patch_of[root];
      }
      ++patch_size[patch_of[t]];
    }
    const std::size_t n_patches = patch_size.size();
    // Patch graph in CSR form, neighbours in edge order.
    std::vector<int> offset(n_patches + 1, 0), neighbour;
    for (auto [a, b] : misoriented)
      if (patch_of[a] != patch_of[b]) {
        ++offset[patch_of[a] + 1];
        ++offset[patch_of[b] + 1];
      }
    for (std::size_t p = 0; p < n_patches; ++p) offset[p + 1] += offset[p];
    neighbour.resize(offset[n_patches]);
    {
      std::vector<int> fill(offset.begin(), offset.end() - 1);
      for (auto [a, b] : misoriented) {
        const int pa = patch_of[a], pb = patch_of[b];
        if (pa == pb) continue;
        neighbour[fill[pa]++] = pb;
        neighbour[fill[pb]++] = pa;
      }
    }
    std::vector<signed char> side(n_patches, -1);
    std::vector<char> patch_flip(n_patches, 0);
    std::vector<int> queue;
    for (std::size_t start = 0; start < n_patches; ++start) {
      if (side[start] >= 0) continue;
      queue.assign(1, static_cast<int>(start));
      side[start] = 0;
      std::size_t faces[2] = {0, 0};
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const int p = queue[q];
        faces[side[p]] += static_cast<std::size_t>(patch_size[p]);
        for (int k = offset[p]; k < offset[p + 1]; ++k)
          if (side[neighbour[k]] < 0) {
            side[neighbour[k]] = static_cast<signed char>(side[p] ^ 1);
            queue.push_back(neighbour[k]);
          }
      }
      const int minority = faces[0] < faces[1] ? 0 : 1;
      for (int p : queue) patch_flip[p] = side[p] == minority;
    }
    for (int t = 0; t < n_tris; ++t) {
      flip[t] = patch_flip[patch_of[t]];
      rep.reoriented_faces += static_cast<std::size_t>(flip[t]);
    }
    if (rep.reoriented_faces > 0)
      rep.nonorientable_edges =
          glue([&](int h) { return forward(h) != (flip[h / 3] != 0); }, nullptr);
  }
  std::vector<Key>().swap(keys);

  // 3 + 4. Corner classes -> mesh vertices -> faces; detach refused triangles and rebuild.
  Mesh& mesh = result.mesh;
  std::vector<char> detached(n_tris, 0);
  std::vector<int> mesh_vertex_origin;
  {
    QuietOpenMesh quiet;
    std::vector<std::pair<int, int>> classes;  // (input vertex, root corner)
    std::vector<int> vertex_of_root(n_he, -1);
    std::vector<int> refused;
    for (;;) {
      UnionFind uf(n_he);
      for (int h = 0; h < n_he; ++h) {
        const int m = mate[h];
        if (m < h || detached[h / 3] || detached[m / 3]) continue;
        // Corner c = 3 t + k sits at from(c). h: a -> b in t, so a's corner in t is h and b's
        // is next(h); likewise for m in u. In the file's winding m runs b -> a, or a -> b when
        // one of the two triangles is reoriented.
        const int next_h = 3 * (h / 3) + (h % 3 + 1) % 3;
        const int next_m = 3 * (m / 3) + (m % 3 + 1) % 3;
        if (flip[h / 3] == flip[m / 3]) {  // the file's windings agree: m runs b -> a
          uf.unite(h, next_m);
          uf.unite(next_h, m);
        } else {
          uf.unite(h, m);
          uf.unite(next_h, next_m);
        }
      }
      classes.clear();
      for (int c = 0; c < n_he; ++c)
        if (uf.find(c) == c) classes.emplace_back(from(c), c);  // corner c is at from(c)
      std::sort(classes.begin(), classes.end());

      mesh.clear();
      mesh.reserve(classes.size(), static_cast<std::size_t>(n_he) / 2 + classes.size(),
                   static_cast<std::size_t>(n_tris));
      mesh_vertex_origin.clear();
      for (const auto& [v, root] : classes) {
        const Vec3& p = soup.points[v];
        vertex_of_root[root] = mesh.add_vertex(p).idx();
        mesh_vertex_origin.push_back(v);
      }
      refused.clear();
      for (int t = 0; t < n_tris; ++t) {
        OpenMesh::VertexHandle vh[3];
        for (int k = 0; k < 3; ++k)
          vh[k] = OpenMesh::VertexHandle(vertex_of_root[uf.find(3 * t + k)]);
        if (flip[t]) std::swap(vh[1], vh[2]);
        if (!mesh.add_face(vh[0], vh[1], vh[2]).is_valid()) refused.push_back(t);
      }
      if (refused.empty()) break;
      // A detached triangle has no glued edge, hence three singleton corner classes: three
      // vertices nobody else uses, so OpenMesh always accepts it. Each round detaches at least
      // one more triangle, so this terminates.
      for (int t : refused) detached[t] = 1;
    }
  }
  rep.isolated_faces = static_cast<std::size_t>(std::count(detached.begin(), detached.end(), 1));

  // Labels.
  {
    auto vorigin = vertex_origin(mesh);
    for (auto vh : mesh.vertices()) vorigin[vh] = mesh_vertex_origin[vh.idx()];
    auto forigin = face_origin(mesh);
    for (auto fh : mesh.faces()) forigin[fh] = tri_face[fh.idx()];
  }

  // 5. Verify.
  if (mesh.n_faces() != tris.size())
    throw Error(ErrorCode::internal, "repair: the mesh has " + std::to_string(mesh.n_faces()) +
                                         " faces for " + std::to_string(tris.size()) +
                                         " triangles");
  for (auto vh : mesh.vertices())
    if (mesh.is_isolated(vh) || !mesh.is_manifold(vh))
      throw Error(ErrorCode::internal, "repair: mesh vertex " + std::to_string(vh.idx()) +
                                           " (input vertex " +
                                           std::to_string(mesh_vertex_origin[vh.idx()]) + ") is " +
                                           (mesh.is_isolated(vh) ? "isolated" : "non-manifold"));
  for (auto fh : mesh.faces()) {
    // The face's vertex cycle must be its triangle's, up to rotation (OpenMesh keeps the order
    // given to add_face but may start the cycle at any corner).
    std::array<int, 3> tri = tris[fh.idx()];
    if (flip[fh.idx()]) std::swap(tri[1], tri[2]);
    auto h = mesh.halfedge_handle(fh);
    int start = -1;
    for (int r = 0; r < 3; ++r)
      if (mesh_vertex_origin[mesh.from_vertex_handle(h).idx()] == tri[r]) start = r;
    bool same = start >= 0;
    for (int r = 0; r < 3 && same; ++r, h = mesh.next_halfedge_handle(h))
      same = mesh_vertex_origin[mesh.from_vertex_handle(h).idx()] == tri[(start + r) % 3];
    if (!same || h != mesh.halfedge_handle(fh))
      throw Error(ErrorCode::internal,
                  "repair: mesh face " + std::to_string(fh.idx()) + " does not match its triangle");
  }

  // Counts.
  std::vector<char> referenced(n_in_vertices, 0);
  for (const auto& tri : tris)
    for (int v : tri) referenced[v] = 1;
  const std::size_t n_referenced =
      static_cast<std::size_t>(std::count(referenced.begin(), referenced.end(), 1));
  rep.isolated_vertices = n_in_vertices - n_referenced;
  rep.split_vertices = mesh.n_vertices() - n_referenced;

  // Degenerate triangles: zero-length edge, or area <= 1e-12 * (bounding-box diagonal)^2.
  {
    Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (std::size_t v = 0; v < n_in_vertices; ++v)
      if (referenced[v]) {
        lo.minimize(soup.points[v]);
        hi.maximize(soup.points[v]);
      }
    const double diag2 = (hi - lo).sqrnorm();
    for (const auto& tri : tris) {
      const Vec3 &a = soup.points[tri[0]], &b = soup.points[tri[1]], &c = soup.points[tri[2]];
      const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
      if (a == b || b == c || c == a || !(area > 1e-12 * diag2)) ++rep.degenerate_faces;
    }
  }

  // Edge-connected components.
  {
    UnionFind uf(mesh.n_faces());
    for (auto eh : mesh.edges()) {
      if (mesh.is_boundary(eh)) continue;
      uf.unite(mesh.face_handle(mesh.halfedge_handle(eh, 0)).idx(),
               mesh.face_handle(mesh.halfedge_handle(eh, 1)).idx());
    }
    for (int f = 0; f < static_cast<int>(mesh.n_faces()); ++f)
      if (uf.find(f) == f) ++rep.components;
  }
}

}  // namespace diskify
