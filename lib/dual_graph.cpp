#include "diskify/dual_graph.hpp"

#include <cmath>
#include <utility>

#include "diskify/error.hpp"

namespace diskify {

const char* to_string(Metric metric) {
  switch (metric) {
    case Metric::geodesic:
      return "geodesic";
    case Metric::isophotic:
      return "isophotic";
  }
  return "?";
}

Metric parse_metric(const std::string& name) {
  if (name == "geodesic") return Metric::geodesic;
  if (name == "isophotic") return Metric::isophotic;
  throw Error(ErrorCode::invalid_option,
              "unknown metric '" + name + "' (expected geodesic or isophotic)");
}

double unfolded_barycenter_distance(const Mesh& mesh, OpenMesh::HalfedgeHandle h) {
  const auto o = mesh.opposite_halfedge_handle(h);
  const Vec3 vi = mesh.point(mesh.from_vertex_handle(h));
  const Vec3 vj = mesh.point(mesh.to_vertex_handle(h));
  const Vec3 vk = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
  const Vec3 vl = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(o)));
  const Vec3 e = vj - vi;
  const double len = e.norm();
  if (!(len > 0.0)) return (vk - vl).norm() / 3.0;  // zero-length shared edge: no plane to unfold
  const Vec3 u = e / len;
  // Coordinates of both apexes in the plane of the edge: along the edge, and distance from it
  // (on opposite sides after unfolding).
  const Vec3 dk = vk - vi, dl = vl - vi;
  const double xk = dk | u, xl = dl | u;
  const double yk = (dk - xk * u).norm(), yl = (dl - xl * u).norm();
  const double dx = xk - xl, dy = yk + yl;
  return std::sqrt(dx * dx + dy * dy) / 3.0;  // eq. (5)
}

namespace {

Vec3 unit_normal(const Mesh& mesh, OpenMesh::FaceHandle f) {
  auto h = mesh.halfedge_handle(f);
  const Vec3 a = mesh.point(mesh.from_vertex_handle(h));
  const Vec3 b = mesh.point(mesh.to_vertex_handle(h));
  const Vec3 c = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
  const Vec3 n = (b - a) % (c - a);
  const double len = n.norm();
  return len > 0.0 ? n / len : Vec3(0, 0, 0);
}

}  // namespace

DualGraph build_dual_graph(const Mesh& mesh, Metric metric) {
  DualGraph dual;
  dual.metric = metric;
  const std::size_t nf = mesh.n_faces();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(3 * nf);
  dual.weight.reserve(3 * nf);
  dual.halfedge.reserve(3 * nf);
  // Faces in index order, halfedges in face order: the edge list is sorted by source.
  for (std::size_t fi = 0; fi < nf; ++fi) {
    const OpenMesh::FaceHandle f(static_cast<int>(fi));
    for (auto h : mesh.fh_range(f)) {
      const auto g = mesh.opposite_face_handle(h);
      if (!g.is_valid()) continue;
      edges.emplace_back(static_cast<std::uint32_t>(fi), static_cast<std::uint32_t>(g.idx()));
      dual.weight.push_back(unfolded_barycenter_distance(mesh, h));
      dual.halfedge.push_back(h.idx());
    }
  }
  if (metric == Metric::isophotic) {
    double mean = 0.0;
    for (double w : dual.weight) mean += w;
    mean = dual.weight.empty() ? 1.0 : mean / double(dual.weight.size());
    const double tie = mean > 0.0 ? 1e-6 / mean : 0.0;
    std::vector<Vec3> normals(nf);
    for (std::size_t fi = 0; fi < nf; ++fi)
      normals[fi] = unit_normal(mesh, OpenMesh::FaceHandle(int(fi)));
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const double dot = normals[edges[i].first] | normals[edges[i].second];
      // eq. (6); the clamp keeps rounding from making the weight negative
      const double iso = std::max(0.0, 1.0 - dot);
      dual.weight[i] = iso + tie * dual.weight[i];
    }
  }
  dual.graph = DualGraph::Graph(boost::edges_are_sorted, edges.begin(), edges.end(),
                                static_cast<std::uint32_t>(nf));
  return dual;
}

}  // namespace diskify
