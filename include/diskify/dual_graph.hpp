#pragma once
/// \file dual_graph.hpp
/// The dual graph of the mesh (faces as nodes, one edge per interior mesh edge) as a Boost.Graph
/// compressed sparse row graph, weighted by a metric (paper section 4.1, appendix B.1).

#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

enum class Metric {
  geodesic,  ///< eq. (5): distance of the two barycenters with the triangle pair unfolded
  isophotic  ///< eq. (6): 1 - n_f . n_g, plus a 1e-6-scaled geodesic tie-breaker (see below)
};

const char* to_string(Metric metric);
/// Parses "geodesic" or "isophotic"; throws diskify::Error(invalid_option) otherwise.
Metric parse_metric(const std::string& name);

struct DualGraph {
  using Graph =
      boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property,
                                         boost::no_property, std::uint32_t, std::uint32_t>;
  Graph graph;                 ///< node i = face i; both directions of every interior edge
  std::vector<double> weight;  ///< per CSR edge index (boost::edge_index)
  std::vector<int> halfedge;   ///< per CSR edge: the mesh halfedge inside the source face
  Metric metric = Metric::geodesic;
};

/// Builds the weighted dual graph in O(|F|). With the isophotic metric, coplanar faces have
/// weight 0, which would leave farthest-point sampling without a farthest point on flat CAD
/// parts; each weight therefore gets 1e-6 times the geodesic weight relative to the mesh's mean
/// geodesic weight: on curved parts the isophotic term dominates by orders of magnitude, on flat
/// parts the geodesic term orders the faces, so samples still spread.
DualGraph build_dual_graph(const Mesh& mesh, Metric metric);

/// Eq. (5): |v_k - v_l| / 3 after unfolding the two triangles of interior halfedge h into a plane
/// (v_k, v_l the apexes opposite the shared edge). Exact for the unfolded barycenter distance.
double unfolded_barycenter_distance(const Mesh& mesh, OpenMesh::HalfedgeHandle h);

}  // namespace diskify
