/// \file parameterize.cpp
/// Tutte's embedding of every disk region (paper section 4.3).
///
/// Cost: faces are grouped by region with one counting sort; every per-region step (local
/// numbering, boundary walk, connectivity check, Laplacian assembly, solve, UV write) touches only
/// the region's own faces, vertices and halfedges. Scratch arrays of mesh size are stamped with
/// the region id instead of being cleared, so many small regions cost O(F) in total (plus the
/// sparse factorizations, which are near-linear for these planar systems).

#include "diskify/parameterize.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "diskify/error.hpp"

namespace diskify {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
/// Boundary edges shorter than this fraction of the loop's mean edge length are lengthened to it.
constexpr double kBoundaryEdgeFloor = 1e-3;
/// A UV triangle is degenerate when |signed area| <= kDegenerateRelArea * A, A = the sum of
/// |signed area| over the chart's UV triangles (about pi for a Tutte chart). With UVs of size ~1
/// the rounding error of a corner is ~1e-16, so such an area is at the level of rounding noise.
/// Flipped (signed area < 0) and degenerate are counted independently: a triangle can be both.
constexpr double kDegenerateRelArea = 1e-14;

[[noreturn]] void not_a_disk(int region, const std::string& why) {
  throw Error(ErrorCode::topology,
              "region " + std::to_string(region) + " is not a disk (" + why + ")");
}

/// Faces of region r are faces[start[r] .. start[r + 1]).
struct FacesByRegion {
  std::vector<int> start;
  std::vector<int> faces;
  int regions() const { return static_cast<int>(start.size()) - 1; }
};

/// Counting sort of the faces by region id. Ids must be 0..k-1 with every id used.
FacesByRegion group_faces_by_region(const Mesh& mesh, const OpenMesh::FProp<int>& region) {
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

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

}  // namespace

ParameterizeResult parameterize_tutte(Mesh& mesh, const ParameterizeOptions& /*options*/) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  using OpenMesh::VertexHandle;

  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const FacesByRegion groups = group_faces_by_region(mesh, region);
  const int k = groups.regions();

  ParameterizeResult result;
  result.charts = static_cast<std::size_t>(k);
  if (k == 0) return result;

  // Scratch of mesh size, stamped with the region id (never cleared).
  std::vector<int> v_stamp(mesh.n_vertices(), -1);   // vertex belongs to the current region
  std::vector<int> v_bstamp(mesh.n_vertices(), -1);  // vertex is on the current boundary loop
  std::vector<int> v_local(mesh.n_vertices(), -1);   // local index (valid when v_stamp == r)
  std::vector<int> h_stamp(mesh.n_halfedges(), -1);  // boundary halfedge already walked
  std::vector<int> f_stamp(mesh.n_faces(), -1);      // face reached by the connectivity search
  // Per-region buffers, reused.
  std::vector<VertexHandle> region_vertices, boundary, interior;
  std::vector<HalfedgeHandle> boundary_halfedges;
  std::vector<double> edge_length;
  std::vector<Vec2> boundary_uv;
  std::vector<int> stack;
  std::vector<double> areas;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::SparseMatrix<double> laplacian;
  Eigen::Matrix<double, Eigen::Dynamic, 2> rhs, solution;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;

  const std::size_t step_limit = mesh.n_halfedges() + 1;
  auto in_region = [&](HalfedgeHandle h, int r) {
    return !mesh.is_boundary(h) && region[mesh.face_handle(h)] == r;
  };

  for (int r = 0; r < k; ++r) {
    const int* faces = groups.faces.data() + groups.start[r];
    const int nf = groups.start[r + 1] - groups.start[r];

    // 1. Vertices and boundary halfedges of the region.
    region_vertices.clear();
    boundary_halfedges.clear();
    for (int i = 0; i < nf; ++i) {
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
        const VertexHandle v = mesh.to_vertex_handle(h);
        if (v_stamp[v.idx()] != r) {
          v_stamp[v.idx()] = r;
          region_vertices.push_back(v);
        }
        if (!in_region(mesh.opposite_halfedge_handle(h), r)) boundary_halfedges.push_back(h);
      }
    }
    if (boundary_halfedges.empty()) not_a_disk(r, "no boundary: closed surface");

    // 2. Walk the boundary loops. Loop order: vertex i is from_vertex of the i-th halfedge; the
    // region's faces lie to the left, so increasing angle on the circle is counter-clockwise.
    boundary.clear();
    edge_length.clear();
    int loops = 0;
    for (HalfedgeHandle h0 : boundary_halfedges) {
      if (h_stamp[h0.idx()] == r) continue;
      ++loops;
      HalfedgeHandle h = h0;
      std::size_t steps = 0;
      do {
        if (h_stamp[h.idx()] == r || ++steps > step_limit)
          throw Error(ErrorCode::topology,
                      "region " + std::to_string(r) +
                          ": boundary walk does not close (non-manifold mesh?)");
        h_stamp[h.idx()] = r;
        const VertexHandle v = mesh.from_vertex_handle(h);
        if (v_bstamp[v.idx()] == r)
          not_a_disk(r, "boundary vertex " + std::to_string(v.idx()) + " is visited twice");
        v_bstamp[v.idx()] = r;
        if (loops == 1) {
          v_local[v.idx()] = static_cast<int>(boundary.size());
          boundary.push_back(v);
          edge_length.push_back(mesh.calc_edge_length(h));
        }
        // Next boundary halfedge out of to_vertex(h): rotate inside the region around it.
        HalfedgeHandle next = mesh.next_halfedge_handle(h);
        while (in_region(mesh.opposite_halfedge_handle(next), r)) {
          next = mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(next));
          if (++steps > step_limit)
            throw Error(ErrorCode::topology,
                        "region " + std::to_string(r) + ": boundary walk does not close");
        }
        h = next;
      } while (h != h0);
    }
    if (loops != 1) not_a_disk(r, std::to_string(loops) + " boundary loops");

    // 3. Edge-connected, Euler characteristic 1.
    stack.assign(1, faces[0]);
    f_stamp[faces[0]] = r;
    int reached = 0;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      ++reached;
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) {
        const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
        if (!in_region(o, r)) continue;
        const int g = mesh.face_handle(o).idx();
        if (f_stamp[g] != r) {
          f_stamp[g] = r;
          stack.push_back(g);
        }
      }
    }
    if (reached != nf) not_a_disk(r, "not edge-connected");
    const long long n_edges = (3LL * nf + static_cast<long long>(boundary_halfedges.size())) / 2;
    const long long chi = static_cast<long long>(region_vertices.size()) - n_edges + nf;
    if (chi != 1) not_a_disk(r, "Euler characteristic " + std::to_string(chi));

    // 4. Boundary onto the unit circle by (floored) arc length.
    const std::size_t nb = boundary.size();
    double total = 0.0;
    for (double l : edge_length) total += l;
    if (!std::isfinite(total))
      throw Error(ErrorCode::solver,
                  "region " + std::to_string(r) + ": non-finite boundary length (bad coordinates)");
    if (total > 0.0) {
      const double floor = kBoundaryEdgeFloor * total / static_cast<double>(nb);
      total = 0.0;
      for (double& l : edge_length) {
        if (l < floor) l = floor;
        total += l;
      }
    } else {
      for (double& l : edge_length) l = 1.0;
      total = static_cast<double>(nb);
    }
    boundary_uv.resize(nb);
    double arc = 0.0;
    for (std::size_t i = 0; i < nb; ++i) {
      const double angle = kTwoPi * (arc / total);
      boundary_uv[i] = Vec2(std::cos(angle), std::sin(angle));
      arc += edge_length[i];
    }

    // 5. Interior vertices: deg(v) u_v - sum_{interior w} u_w = sum_{boundary b} u_b.
    interior.clear();
    for (VertexHandle v : region_vertices) {
      if (v_bstamp[v.idx()] == r) continue;
      v_local[v.idx()] = static_cast<int>(nb + interior.size());
      interior.push_back(v);
    }
    const int ni = static_cast<int>(interior.size());
    if (ni > 0) {
      triplets.clear();
      rhs.setZero(ni, 2);
      for (int i = 0; i < ni; ++i) {
        int degree = 0;
        for (VertexHandle w : mesh.vv_range(interior[i])) {
          // An interior vertex has its whole fan in the region, so every neighbour is in it.
          if (v_stamp[w.idx()] != r)
            throw Error(ErrorCode::internal, "region " + std::to_string(r) +
                                                 ": interior vertex with a neighbour outside");
          ++degree;
          const int j = v_local[w.idx()];
          if (j >= static_cast<int>(nb)) {
            triplets.emplace_back(i, j - static_cast<int>(nb), -1.0);
          } else {
            rhs(i, 0) += boundary_uv[j][0];
            rhs(i, 1) += boundary_uv[j][1];
          }
        }
        triplets.emplace_back(i, i, static_cast<double>(degree));
      }
      laplacian.resize(ni, ni);
      laplacian.setFromTriplets(triplets.begin(), triplets.end());
      solver.compute(laplacian);
      if (solver.info() != Eigen::Success)
        throw Error(ErrorCode::solver, "region " + std::to_string(r) +
                                           ": Cholesky factorization of the " + std::to_string(ni) +
                                           "x" + std::to_string(ni) + " Laplacian failed");
      solution = solver.solve(rhs);
      if (solver.info() != Eigen::Success)
        throw Error(ErrorCode::solver, "region " + std::to_string(r) + ": Laplacian solve failed");
      if (!solution.allFinite())
        throw Error(ErrorCode::solver,
                    "region " + std::to_string(r) + ": non-finite Tutte solution");
    }

    // 6. Write the corners, classify the triangles.
    auto local_uv = [&](VertexHandle v) {
      const int j = v_local[v.idx()];
      if (j < static_cast<int>(nb)) return boundary_uv[j];
      const int i = j - static_cast<int>(nb);
      return Vec2(solution(i, 0), solution(i, 1));
    };
    areas.resize(static_cast<std::size_t>(nf));
    double chart_area = 0.0;
    for (int i = 0; i < nf; ++i) {
      const HalfedgeHandle h0 = mesh.halfedge_handle(FaceHandle(faces[i]));
      const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
      const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
      const Vec2 a = local_uv(mesh.to_vertex_handle(h0));
      const Vec2 b = local_uv(mesh.to_vertex_handle(h1));
      const Vec2 c = local_uv(mesh.to_vertex_handle(h2));
      uv[h0] = a;
      uv[h1] = b;
      uv[h2] = c;
      areas[i] = signed_area(a, b, c);
      chart_area += std::abs(areas[i]);
    }
    const double threshold = kDegenerateRelArea * chart_area;
    for (int i = 0; i < nf; ++i) {
      if (areas[i] < 0.0) ++result.flipped_triangles;
      if (std::abs(areas[i]) <= threshold) ++result.degenerate_triangles;
    }
  }
  return result;
}

}  // namespace diskify
