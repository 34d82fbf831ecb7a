#include "diskify/merge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>

#include "diskify/error.hpp"
#include "diskify/refine.hpp"
#include "diskify/topology.hpp"

namespace diskify {

double regular_polygon_score(int sides) {
  const double n = double(sides);
  return 2.0 / std::sqrt(n / std::tan(M_PI / n));  // eq. (9)
}

std::vector<double> angle_defects(const Mesh& mesh) {
  std::vector<double> K(mesh.n_vertices(), 0.0);
  for (auto v : mesh.vertices()) K[v.idx()] = mesh.is_boundary(v) ? M_PI : 2.0 * M_PI;
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    for (int i = 0; i < 3; ++i, h = mesh.next_halfedge_handle(h)) {
      // angle at to_vertex(h) between the incoming and outgoing edges
      const auto v = mesh.to_vertex_handle(h);
      const Vec3 a = mesh.point(mesh.from_vertex_handle(h)) - mesh.point(v);
      const Vec3 b =
          mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h))) - mesh.point(v);
      const double na = a.norm(), nb = b.norm();
      if (na > 0.0 && nb > 0.0) {
        const double c = std::clamp((a | b) / (na * nb), -1.0, 1.0);
        K[v.idx()] -= std::acos(c);
      }
    }
  }
  return K;
}

std::vector<double> vertex_sharpness(const Mesh& mesh) {
  const std::vector<double> K = angle_defects(mesh);
  std::vector<double> H(mesh.n_vertices(), 0.0);
  double total_length = 0.0;
  for (auto e : mesh.edges()) total_length += mesh.calc_edge_length(e);
  const double mean_length = mesh.n_edges() ? total_length / double(mesh.n_edges()) : 1.0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const Vec3 n0 = mesh.calc_face_normal(mesh.face_handle(h));
    const Vec3 n1 = mesh.calc_face_normal(mesh.face_handle(mesh.opposite_halfedge_handle(h)));
    const double l0 = n0.norm(), l1 = n1.norm();
    if (!(l0 > 0.0 && l1 > 0.0)) continue;
    const double theta = std::acos(std::clamp((n0 | n1) / (l0 * l1), -1.0, 1.0));
    const double contribution = 0.25 * theta * mesh.calc_edge_length(e) / mean_length;
    H[mesh.from_vertex_handle(h).idx()] += contribution;
    H[mesh.to_vertex_handle(h).idx()] += contribution;
  }
  std::vector<double> s(mesh.n_vertices());
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::abs(K[i]) + std::abs(H[i]);
  return s;
}

namespace {

struct Candidate {
  double score;
  int a, b;
  unsigned version_a, version_b;
  bool operator<(const Candidate& o) const {  // priority_queue pops the largest
    if (score != o.score) return score < o.score;
    return std::tie(o.a, o.b) < std::tie(a, b);  // lower ids first
  }
};

class Merger {
 public:
  Merger(const Mesh& mesh, std::vector<int>& labels, const MergeOptions& options, double threshold)
      : mesh_(mesh), labels_(labels), options_(options), threshold_(threshold) {}

  MergeResult run();

 private:
  int find(int r) {
    while (parent_[r] != r) r = parent_[r] = parent_[parent_[r]];
    return r;
  }
  int region_of(OpenMesh::FaceHandle f) { return f.is_valid() ? find(labels_[f.idx()]) : -1; }
  bool inside(OpenMesh::HalfedgeHandle h, int r) { return region_of(mesh_.face_handle(h)) == r; }
  OpenMesh::HalfedgeHandle next_on_boundary(OpenMesh::HalfedgeHandle h, int r) {
    auto n = mesh_.next_halfedge_handle(h);
    while (inside(mesh_.opposite_halfedge_handle(n), r))
      n = mesh_.next_halfedge_handle(mesh_.opposite_halfedge_handle(n));
    return n;
  }
  void evaluate(int r);
  void drain();
  void merge(int a, int b);

  const Mesh& mesh_;
  std::vector<int>& labels_;
  const MergeOptions& options_;
  const double threshold_;
  std::vector<int> parent_;
  std::vector<unsigned> version_;
  std::vector<double> area_;
  std::vector<double> perimeter_;  // boundary length of each region (mesh boundary included)
  bool round_enough(int r, int j, double shared) const {
    const double p = perimeter_[r] + perimeter_[j] - 2.0 * shared, a = area_[r] + area_[j];
    return p >= options_.min_roundness * std::sqrt(a);
  }
  std::vector<OpenMesh::HalfedgeHandle> start_;  // a boundary halfedge of each region
  std::vector<double> sharpness_;
  bool small_phase_ = false;            // second pass: absorb small charts
  std::vector<int> component_;          // connected component per region
  std::vector<double> component_area_;  // per component
  // Per-neighbour accumulators of evaluate(), indexed by region id.
  std::vector<int> acc_vertices_, acc_edges_;
  std::vector<double> acc_length_, acc_sharp_;
  std::vector<int> touched_;
  std::priority_queue<Candidate> queue_;
  MergeResult result_;
};

void Merger::evaluate(int r) {
  ++result_.evaluations;
  touched_.clear();
  auto touch = [&](int j) {
    if (acc_vertices_[j] == 0 && acc_edges_[j] == 0) touched_.push_back(j);
  };
  std::vector<int> around;
  double perimeter = 0.0;
  const auto h0 = start_[r];
  auto h = h0;
  std::size_t steps = 0;
  do {
    if (++steps > mesh_.n_halfedges())
      throw Error(ErrorCode::topology, "merge: region boundary walk does not close");
    // Loop vertex from_vertex(h): every other region touching it shares that vertex with r.
    const auto v = mesh_.from_vertex_handle(h);
    around.clear();
    for (auto f : mesh_.vf_range(v)) {
      const int j = region_of(f);
      if (j != r && std::find(around.begin(), around.end(), j) == around.end()) around.push_back(j);
    }
    for (int j : around) {
      touch(j);
      ++acc_vertices_[j];
      acc_sharp_[j] += sharpness_.empty() ? 0.0 : sharpness_[v.idx()];
    }
    // Loop edge: shared with the region on the other side (none on the mesh boundary).
    const int o = region_of(mesh_.opposite_face_handle(h));
    const double length = mesh_.calc_edge_length(h);
    perimeter += length;
    if (o >= 0) {
      touch(o);
      ++acc_edges_[o];
      acc_length_[o] += length;
    }
    h = next_on_boundary(h, r);
  } while (h != h0);

  perimeter_[r] = perimeter;
  for (int j : touched_) {
    // The intersection lies on r's boundary circle; unless it is the whole circle it is a union
    // of arcs and points, each with V - E = 1. So chi(S_r n S_j) = V - E = 1 <=> one segment.
    // A neighbour not evaluated yet has no perimeter; its own evaluation pushes the pair.
    const bool segment = acc_edges_[j] >= 1 && acc_vertices_[j] - acc_edges_[j] == 1 &&
                         perimeter_[j] > 0.0 && round_enough(r, j, acc_length_[j]);
    if (segment && small_phase_) {
      const double small = std::min(area_[r], area_[j]);
      if (small < options_.small_chart * component_area_[component_[r]]) {
        const int a = std::min(r, j), b = std::max(r, j);
        const double score = small > 0.0 ? acc_length_[j] / std::sqrt(small)
                                         : std::numeric_limits<double>::infinity();
        queue_.push({score, a, b, version_[a], version_[b]});
      }
    } else if (segment) {
      double score;
      if (options_.score == MergeScore::perimeter_area) {
        const double a = std::max(area_[r], area_[j]);
        score = a > 0.0 ? acc_length_[j] / std::sqrt(a)  // eq. (8)
                        : std::numeric_limits<double>::infinity();
      } else {
        score = acc_sharp_[j] > 0.0 ? 1.0 / acc_sharp_[j]  // reciprocal of eq. (10)
                                    : std::numeric_limits<double>::infinity();
      }
      if (score >= threshold_) {
        const int a = std::min(r, j), b = std::max(r, j);
        queue_.push({score, a, b, version_[a], version_[b]});
      }
    }
    acc_vertices_[j] = acc_edges_[j] = 0;
    acc_length_[j] = acc_sharp_[j] = 0.0;
  }
}

void Merger::merge(int a, int b) {
  // a < b; the union keeps id a.
  auto keep_start = [&](OpenMesh::HalfedgeHandle h) {
    const int o = region_of(mesh_.opposite_face_handle(h));
    return o != a && o != b;
  };
  OpenMesh::HalfedgeHandle start;
  if (keep_start(start_[a])) {
    start = start_[a];
  } else if (keep_start(start_[b])) {
    start = start_[b];
  } else {
    auto h = start_[a];
    do {
      h = next_on_boundary(h, a);
    } while (!keep_start(h) && h != start_[a]);
    if (!keep_start(h)) throw Error(ErrorCode::topology, "merge: union of two disks is closed");
    start = h;
  }
  parent_[b] = a;
  area_[a] += area_[b];
  ++version_[a];
  ++version_[b];
  start_[a] = start;
  ++result_.merges;
}

void Merger::drain() {
  while (!queue_.empty()) {
    const Candidate c = queue_.top();
    queue_.pop();
    if (parent_[c.a] != c.a || parent_[c.b] != c.b) continue;
    if (version_[c.a] != c.version_a || version_[c.b] != c.version_b) continue;  // stale
    merge(c.a, c.b);
    evaluate(c.a);
  }
}

MergeResult Merger::run() {
  const int k = compact_labels(labels_);
  result_.regions_in = std::size_t(k);
  result_.threshold = threshold_;
  parent_.resize(std::size_t(k));
  std::iota(parent_.begin(), parent_.end(), 0);
  version_.assign(std::size_t(k), 0);
  area_.assign(std::size_t(k), 0.0);
  perimeter_.assign(std::size_t(k), 0.0);
  start_.assign(std::size_t(k), OpenMesh::HalfedgeHandle());
  acc_vertices_.assign(std::size_t(k), 0);
  acc_edges_.assign(std::size_t(k), 0);
  acc_length_.assign(std::size_t(k), 0.0);
  acc_sharp_.assign(std::size_t(k), 0.0);
  if (options_.score == MergeScore::sharpness) sharpness_ = vertex_sharpness(mesh_);

  for (auto f : mesh_.faces()) {
    const int r = labels_[f.idx()];
    area_[r] += mesh_.calc_face_area(f);
    if (start_[r].is_valid()) continue;
    for (auto h : mesh_.fh_range(f))
      if (region_of(mesh_.opposite_face_handle(h)) != r) {
        start_[r] = h;
        break;
      }
  }
  // Entry check: every region a disk (the merge test relies on it).
  if (auto bad = non_disk_regions(mesh_, labels_, k); !bad.empty())
    throw Error(ErrorCode::topology, "merge: region " + std::to_string(bad[0]) + " is not a disk");
  for (int r = 0; r < k; ++r) evaluate(r);
  drain();  // Algorithm 2: pop the best pair while its score >= threshold
  const std::size_t merges = result_.merges;
  if (options_.small_chart > 0.0) {
    small_phase_ = true;
    const ComponentTopology ct = component_topology(mesh_);
    component_.assign(std::size_t(k), 0);
    component_area_.assign(ct.components.size(), 0.0);
    for (auto f : mesh_.faces()) {
      const int c = ct.face_component[f.idx()];
      component_[labels_[f.idx()]] = c;
      component_area_[std::size_t(c)] += mesh_.calc_face_area(f);
    }
    for (int r = 0; r < k; ++r)
      if (parent_[r] == r) evaluate(r);
    drain();
  }
  result_.small_merges = result_.merges - merges;
  result_.merges = merges;
  for (int& l : labels_) l = find(l);
  result_.regions = std::size_t(compact_labels(labels_));
  // Exit check: merging kept every region a disk (eq. 3).
  if (auto bad = non_disk_regions(mesh_, labels_, int(result_.regions)); !bad.empty())
    throw Error(ErrorCode::topology,
                "merge: merged region " + std::to_string(bad[0]) + " is not a disk");
  return result_;
}

}  // namespace

MergeResult merge_regions(const Mesh& mesh, std::vector<int>& labels, const MergeOptions& options) {
  double threshold = options.threshold;
  if (threshold < 0.0)
    threshold = options.score == MergeScore::perimeter_area ? regular_polygon_score(5) : 1e-2;
  Merger merger(mesh, labels, options, threshold);
  return merger.run();
}

}  // namespace diskify
