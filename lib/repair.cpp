// Polygon soup -> manifold, consistently oriented triangle mesh.
//
// The construction is total: it never fails on a soup with at least one usable triangle.
//  1. Faces with < 3 corners or a repeated index are skipped; the others are fan-triangulated
//     (v0, v_{i+1}, v_{i+2}). Mesh face i is triangle i.
//  2. Directed halfedges are grouped by undirected edge (one sort). Two halfedges are glued iff
//     they run in opposite directions. A group of exactly two same-direction halfedges is a
//     misoriented edge (left unglued). A group of > 2 halfedges is a non-manifold edge: we glue
//     greedily and deterministically -- repeatedly take the lowest-numbered unglued halfedge
//     (3 * triangle + slot) and glue it to the lowest-numbered unglued one running the other
//     way, if any. For three halfedges this is the single pair (lowest halfedge, lowest opposite
//     one); for four or more, e.g. two closed sheets touching along an edge, each sheet can keep
//     its own seam. Everything left over becomes boundary.
//  3. The corners (triangle, slot) of one input vertex are joined across glued edges
//     (union-find). Each corner has at most two glued edges at its vertex, so every class is a
//     fan (a path or a cycle of triangles) and becomes one mesh vertex.
//  4. Mesh vertices are created by (input vertex, smallest corner id), then the triangles are
//     added in order. Should OpenMesh refuse a triangle (the fans of step 3 can still make two
//     triangles claim the same directed edge, e.g. next to a face folded back onto its
//     neighbour: 6 triangles in the 28 shared meshes), the triangle is detached -- its glued
//     edges are unglued, which gives it three vertices of its own -- and the mesh is rebuilt
//     from scratch, so mesh face index == triangle index always holds. Each round detaches at
//     least one more triangle, so this terminates (in one extra round on every shared mesh).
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
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "detail/streams.hpp"
#include "diskify/error.hpp"

namespace diskify {
namespace {

/// Union-find whose root is always the smallest element of its class.
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a < b)
      parent_[b] = a;
    else if (b < a)
      parent_[a] = b;
  }

 private:
  std::vector<int> parent_;
};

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

bool has_repeated_index(const int* idx, int d) {
  if (d <= 16) {
    for (int i = 0; i < d; ++i)
      for (int j = i + 1; j < d; ++j)
        if (idx[i] == idx[j]) return true;
    return false;
  }
  std::vector<int> s(idx, idx + d);
  std::sort(s.begin(), s.end());
  return std::adjacent_find(s.begin(), s.end()) != s.end();
}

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

  // 1. Triangles.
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
    if (has_repeated_index(idx, d)) {
      ++rep.skipped_repeated_index_faces;
      continue;
    }
    if (d > 3) ++rep.polygons_triangulated;
    result.first_triangle[f] = static_cast<int>(tris.size());
    for (int i = 0; i + 2 < d; ++i) {
      tris.push_back({idx[0], idx[i + 1], idx[i + 2]});
      tri_face.push_back(static_cast<int>(f));
    }
  }
  if (tris.empty())
    throw Error(
        ErrorCode::invalid_input,
        "no usable faces: all " + std::to_string(n_in_faces) + " input faces were skipped (" +
            std::to_string(rep.skipped_small_faces) + " with fewer than 3 corners, " +
            std::to_string(rep.skipped_repeated_index_faces) + " with a repeated vertex index)");
  if (tris.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3))
    throw Error(ErrorCode::invalid_input,
                "repair: too many triangles (" + std::to_string(tris.size()) + ")");
  const int n_tris = static_cast<int>(tris.size());
  const int n_he = 3 * n_tris;
  rep.triangles = tris.size();

  // 2. Glue halfedges. Halfedge h = 3 t + k runs tris[t][k] -> tris[t][(k + 1) % 3].
  auto from = [&](int h) { return tris[h / 3][h % 3]; };
  auto to = [&](int h) { return tris[h / 3][(h % 3 + 1) % 3]; };
  auto forward = [&](int h) { return from(h) < to(h); };
  std::vector<int> mate(n_he, -1);
  {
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
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i + 1;
      while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
      const std::size_t n = j - i;
      if (n == 2) {
        const int a = keys[i].he, b = keys[i + 1].he;
        if (forward(a) != forward(b)) {
          mate[a] = b;
          mate[b] = a;
        } else {
          ++rep.misoriented_edges;
        }
      } else if (n > 2) {
        // Greedy "lowest unglued halfedge with the lowest unglued opposite one" is the same as
        // zipping the forward and the backward halfedges, each in increasing order: O(n).
        ++rep.nonmanifold_edges;
        std::size_t f = i, b = i;
        for (;;) {
          while (f < j && !forward(keys[f].he)) ++f;
          while (b < j && forward(keys[b].he)) ++b;
          if (f == j || b == j) break;
          mate[keys[f].he] = keys[b].he;
          mate[keys[b].he] = keys[f].he;
          ++f;
          ++b;
        }
      }
      i = j;
    }
  }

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
        // h: a -> b in t, m: b -> a in u. Corner of a in t is h, of b in t is next(h); corner of
        // b in u is m, of a in u is next(m).
        const int next_h = 3 * (h / 3) + (h % 3 + 1) % 3;
        const int next_m = 3 * (m / 3) + (m % 3 + 1) % 3;
        uf.unite(h, next_m);
        uf.unite(next_h, m);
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
    const auto& tri = tris[fh.idx()];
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
