/// \file smooth_seams.cpp
/// Seam straightening: per boundary segment an A* shortest path between its two junctions, then
/// the faces between the old and the new path move across, one locally checked face at a time.
///
/// Why a face move is safe (A, B disks; f in X, moving to Y, {X, Y} = {A, B}): gluing a triangle
/// to a disk along one arc of both boundaries gives a disk (chi = 1 + 1 - 1, no pinch vertex);
/// taking it away leaves a disk when the triangle meets the rest in one arc and no vertex of the
/// triangle is left with two separate wedges of the rest (chi stays 1; a disk minus such a
/// triangle stays edge-connected). Requiring all three edge neighbours in A or B keeps every
/// boundary edge with a third region where it is; requiring both X and Y to stay at every vertex
/// that lies on the mesh boundary or touches a third region keeps every junction.

#include "diskify/smooth_seams.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <queue>
#include <string>
#include <tuple>
#include <utility>

#include "diskify/error.hpp"
#include "diskify/topology.hpp"

namespace diskify {

namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

struct Segment {
  int a = -1, b = -1;                ///< the two regions, a < b
  std::vector<HalfedgeHandle> path;  ///< from one junction to the other
  double length = 0.0;
  unsigned version_a = ~0u, version_b = ~0u;  ///< region versions at the last try
  bool straightened = false;
};

class Smoother {
 public:
  Smoother(const Mesh& mesh, std::vector<int>& labels, const SmoothSeamsOptions& options,
           const std::vector<int>* only)
      : mesh_(mesh),
        labels_(labels),
        options_(options),
        only_(only),
        edge_s_(mesh.n_edges(), 0),
        edge_p_(mesh.n_edges(), 0),
        vertex_seen_(mesh.n_vertices(), 0),
        vertex_corridor_(options.corridor > 0 ? mesh.n_vertices() : 0, 0),
        vertex_allowed_(mesh.n_vertices(), 0),
        allowed_value_(mesh.n_vertices(), 0),
        dist_(mesh.n_vertices(), 0.0),
        parent_(mesh.n_vertices()),
        face_pocket_(mesh.n_faces(), 0),
        face_target_(mesh.n_faces(), -1) {}

  SmoothSeamsResult run();

 private:
  int label(FaceHandle f) const { return f.is_valid() ? labels_[std::size_t(f.idx())] : -1; }
  bool is_seam(EdgeHandle e) const {
    if (mesh_.is_boundary(e)) return false;
    const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    return label(mesh_.face_handle(h)) != label(mesh_.opposite_face_handle(h));
  }
  void next_epoch();
  void find_segments();
  void run_passes();
  bool try_segment(Segment& s);
  bool edge_usable(EdgeHandle e, int a, int b) const;
  bool inner_vertex(VertexHandle v, int a, int b);
  void mark_corridor(const Segment& s);
  bool shortest_path(const Segment& s, std::vector<HalfedgeHandle>& path, double& length);
  bool collect_pockets(const Segment& s, const std::vector<HalfedgeHandle>& path);
  bool can_move(FaceHandle f, int to, int a, int b) const;
  void move(FaceHandle f, int to);
  void undo();

  const Mesh& mesh_;
  std::vector<int>& labels_;
  const SmoothSeamsOptions& options_;
  const std::vector<int>* only_;       // the regions whose segments are tried (null: all)
  std::vector<int> size_;              // faces per region
  double pocket_out_[2] = {0.0, 0.0};  // area of this try's pocket leaving left / right
  std::vector<unsigned> version_;      // bumped when a region changes
  std::vector<Segment> segments_;
  // Scratch, stamped with epoch_ (never cleared per try).
  std::uint32_t epoch_ = 0;
  std::vector<std::uint32_t> edge_s_, edge_p_;  // edge on the old / new path
  std::vector<std::uint32_t> vertex_seen_;      // A* reached the vertex
  std::vector<std::uint32_t> vertex_corridor_;  // within options_.corridor rings of the old path
  std::vector<std::uint32_t> vertex_allowed_;   // allowed_value_ is valid
  std::vector<char> allowed_value_;
  std::vector<double> dist_;
  std::vector<HalfedgeHandle> parent_;
  std::vector<std::uint32_t> face_pocket_;  // the face lies between the old and the new path
  std::vector<int> face_target_;
  std::vector<int> pocket_;                 // pocket faces of the current try
  std::vector<std::pair<int, int>> moved_;  // (face, previous label) of this try
  std::vector<char> listed_;                // per region: in *only_
  SmoothSeamsResult result_;
};

void Smoother::next_epoch() {
  if (++epoch_ != 0) return;
  for (auto* v :
       {&edge_s_, &edge_p_, &vertex_seen_, &vertex_corridor_, &vertex_allowed_, &face_pocket_})
    std::fill(v->begin(), v->end(), 0u);
  epoch_ = 1;
}

void Smoother::find_segments() {
  // A junction: a seam vertex on the mesh boundary, or one with other than two seam edges
  // (three or more regions meet there).
  std::vector<int> seam_degree(mesh_.n_vertices(), 0);
  std::vector<char> seam(mesh_.n_edges(), 0);
  for (auto e : mesh_.edges()) {
    if (!is_seam(e)) continue;
    seam[std::size_t(e.idx())] = 1;
    const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    ++seam_degree[std::size_t(mesh_.from_vertex_handle(h).idx())];
    ++seam_degree[std::size_t(mesh_.to_vertex_handle(h).idx())];
  }
  auto junction = [&](VertexHandle v) {
    const int d = seam_degree[std::size_t(v.idx())];
    return d > 0 && (d != 2 || mesh_.is_boundary(v));
  };
  std::vector<char> visited(mesh_.n_edges(), 0);
  for (auto v : mesh_.vertices()) {
    if (!junction(v)) continue;
    for (auto h0 : mesh_.voh_range(v)) {
      const EdgeHandle e0 = mesh_.edge_handle(h0);
      if (!seam[std::size_t(e0.idx())] || visited[std::size_t(e0.idx())]) continue;
      Segment s;
      HalfedgeHandle h = h0;
      while (true) {
        visited[std::size_t(mesh_.edge_handle(h).idx())] = 1;
        s.path.push_back(h);
        s.length += mesh_.calc_edge_length(h);
        const VertexHandle x = mesh_.to_vertex_handle(h);
        if (junction(x)) break;
        // x has exactly two seam edges: continue on the other one.
        HalfedgeHandle next;
        for (auto g : mesh_.voh_range(x))
          if (seam[std::size_t(mesh_.edge_handle(g).idx())] &&
              mesh_.edge_handle(g) != mesh_.edge_handle(h))
            next = g;
        if (!next.is_valid() || visited[std::size_t(mesh_.edge_handle(next).idx())])
          throw Error(ErrorCode::internal, "smooth_seams: broken seam walk");
        h = next;
      }
      const int la = label(mesh_.face_handle(h0)), lb = label(mesh_.opposite_face_handle(h0));
      s.a = std::min(la, lb);
      s.b = std::max(la, lb);
      if (only_ && !(listed_[std::size_t(s.a)] && listed_[std::size_t(s.b)])) continue;
      segments_.push_back(std::move(s));
    }
  }
  result_.segments = segments_.size();
  // What is left are closed seams through no junction (the seam of a closed genus-0 surface in
  // two regions). They are left alone: a closed curve has no two fixed ends, and shortening it
  // shrinks one region to a sliver (curve-shortening flow), which no unwrap wants.
  for (auto e : mesh_.edges()) {
    if (!seam[std::size_t(e.idx())] || visited[std::size_t(e.idx())]) continue;
    ++result_.loops;
    HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
    while (!visited[std::size_t(mesh_.edge_handle(h).idx())]) {
      visited[std::size_t(mesh_.edge_handle(h).idx())] = 1;
      const VertexHandle x = mesh_.to_vertex_handle(h);
      for (auto g : mesh_.voh_range(x))
        if (seam[std::size_t(mesh_.edge_handle(g).idx())] &&
            mesh_.edge_handle(g) != mesh_.edge_handle(h)) {
          h = g;
          break;
        }
    }
  }
}

/// An edge the new path may use: inside the mesh, both faces in A or B, and if it separates A
/// from B it belongs to the old path (no other A-B boundary may be touched).
bool Smoother::edge_usable(EdgeHandle e, int a, int b) const {
  if (mesh_.is_boundary(e)) return false;
  const HalfedgeHandle h = mesh_.halfedge_handle(e, 0);
  const int l0 = label(mesh_.face_handle(h)), l1 = label(mesh_.opposite_face_handle(h));
  if ((l0 != a && l0 != b) || (l1 != a && l1 != b)) return false;
  return l0 == l1 || edge_s_[std::size_t(e.idx())] == epoch_;
}

/// A vertex the new path may pass through: off the mesh boundary, all its faces in A or B, and
/// every A-B boundary edge at it on the old path.
bool Smoother::inner_vertex(VertexHandle v, int a, int b) {
  const std::size_t i = std::size_t(v.idx());
  if (vertex_allowed_[i] == epoch_) return allowed_value_[i] != 0;
  bool ok = !mesh_.is_boundary(v);
  if (ok)
    for (auto h : mesh_.voh_range(v)) {
      const int l = label(mesh_.face_handle(h));
      if ((l != a && l != b) || !edge_usable(mesh_.edge_handle(h), a, b)) {
        ok = false;
        break;
      }
    }
  vertex_allowed_[i] = epoch_;
  allowed_value_[i] = ok ? 1 : 0;
  return ok;
}

/// Stamps the vertices within options_.corridor edge rings of the segment's vertices.
void Smoother::mark_corridor(const Segment& s) {
  std::vector<int> ring, next;
  auto mark = [&](VertexHandle v, std::vector<int>& into) {
    std::uint32_t& stamp = vertex_corridor_[std::size_t(v.idx())];
    if (stamp == epoch_) return;
    stamp = epoch_;
    into.push_back(v.idx());
  };
  mark(mesh_.from_vertex_handle(s.path.front()), ring);
  for (HalfedgeHandle h : s.path) mark(mesh_.to_vertex_handle(h), ring);
  for (int step = 0; step < options_.corridor; ++step) {
    next.clear();
    for (int v : ring)
      for (auto y : mesh_.vv_range(VertexHandle(v))) mark(y, next);
    ring.swap(next);
  }
}

/// A* from the segment's first vertex to its last over usable edges and inner vertices, with the
/// straight-line distance to the goal as the (consistent) heuristic; only paths shorter than
/// (1 - min_gain) x the segment's length are explored.
bool Smoother::shortest_path(const Segment& s, std::vector<HalfedgeHandle>& path, double& length) {
  const VertexHandle u = mesh_.from_vertex_handle(s.path.front());
  const VertexHandle w = mesh_.to_vertex_handle(s.path.back());
  const double bound = s.length * (1.0 - options_.min_gain);
  const Vec3 goal = mesh_.point(w);
  auto heuristic = [&](VertexHandle x) { return (mesh_.point(x) - goal).norm(); };
  using Entry = std::tuple<double, int, double>;  // (g + h, vertex, g): ties by vertex index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  dist_[std::size_t(u.idx())] = 0.0;
  vertex_seen_[std::size_t(u.idx())] = epoch_;
  parent_[std::size_t(u.idx())] = HalfedgeHandle();
  open.emplace(heuristic(u), u.idx(), 0.0);
  while (!open.empty()) {
    const auto [f, xi, g] = open.top();
    open.pop();
    (void)f;
    if (g > dist_[std::size_t(xi)]) continue;  // stale
    const VertexHandle x(xi);
    if (x == w) {
      length = g;
      path.clear();
      for (VertexHandle y = w; y != u;) {
        const HalfedgeHandle h = parent_[std::size_t(y.idx())];
        path.push_back(h);
        y = mesh_.from_vertex_handle(h);
      }
      std::reverse(path.begin(), path.end());
      return true;
    }
    for (auto h : mesh_.voh_range(x)) {
      const VertexHandle y = mesh_.to_vertex_handle(h);
      if (y == u || !edge_usable(mesh_.edge_handle(h), s.a, s.b)) continue;
      const std::size_t yi = std::size_t(y.idx());
      if (options_.corridor > 0 && vertex_corridor_[yi] != epoch_) continue;
      if (y != w && !inner_vertex(y, s.a, s.b)) continue;
      const double d = g + mesh_.calc_edge_length(h);
      if (vertex_seen_[yi] == epoch_ && d >= dist_[yi]) continue;
      const double key = d + heuristic(y);
      if (!(key < bound)) continue;
      vertex_seen_[yi] = epoch_;
      dist_[yi] = d;
      parent_[yi] = h;
      open.emplace(key, y.idx(), d);
    }
  }
  return false;
}

/// The faces between the old path S and the new path P. Orient S with region L on its left.
/// Where P leaves S into R, the faces enclosed lie left of P (R faces that join L); where it
/// leaves into L, right of P (L faces that join R). Each pocket is flooded from a face beside
/// P without crossing S or P; a flood that reaches the mesh boundary or another boundary is no
/// pocket (the two paths do not bound a disk there) and the try is abandoned.
bool Smoother::collect_pockets(const Segment& s, const std::vector<HalfedgeHandle>& path) {
  const int left = label(mesh_.face_handle(s.path.front()));
  const int right = left == s.a ? s.b : s.a;
  for (HalfedgeHandle h : s.path)
    if (label(mesh_.face_handle(h)) != left) return false;
  pocket_.clear();
  pocket_out_[0] = pocket_out_[1] = 0.0;
  std::vector<int> stack;
  std::size_t from_left = 0, from_right = 0;
  for (HalfedgeHandle p : path) {
    if (edge_s_[std::size_t(mesh_.edge_handle(p).idx())] == epoch_) continue;
    const int side = label(mesh_.face_handle(p));
    if (side != label(mesh_.opposite_face_handle(p))) return false;
    const FaceHandle seed = side == right ? mesh_.face_handle(p) : mesh_.opposite_face_handle(p);
    const int target = side == right ? left : right;
    if (face_pocket_[std::size_t(seed.idx())] == epoch_) continue;
    face_pocket_[std::size_t(seed.idx())] = epoch_;
    stack.assign(1, seed.idx());
    while (!stack.empty()) {
      const FaceHandle g(stack.back());
      stack.pop_back();
      pocket_.push_back(g.idx());
      face_target_[std::size_t(g.idx())] = target;
      pocket_out_[side == left ? 0 : 1] += mesh_.calc_face_area(g);
      std::size_t& count = side == left ? from_left : from_right;
      if (++count >= std::size_t(size_[std::size_t(side)])) return false;  // would empty it
      for (auto h : mesh_.fh_range(g)) {
        const std::size_t e = std::size_t(mesh_.edge_handle(h).idx());
        if (edge_s_[e] == epoch_ || edge_p_[e] == epoch_) continue;
        const FaceHandle n = mesh_.opposite_face_handle(h);
        if (!n.is_valid() || label(n) != side) return false;  // escaped
        if (face_pocket_[std::size_t(n.idx())] == epoch_) continue;
        face_pocket_[std::size_t(n.idx())] = epoch_;
        stack.push_back(n.idx());
      }
    }
  }
  if (pocket_.empty()) return false;
  // The faces that change sides form a strip along the old path: on each side at most
  // max_strip_width mean edge lengths of the segment wide, on average. Straightening a zig-zag
  // moves thin strips; this keeps a segment whose two ends are close (two junctions on one
  // hole) from sweeping a whole region into a sliver.
  const double mean_edge = s.length / double(s.path.size());
  const double bound = options_.max_strip_width * mean_edge * s.length;
  if (pocket_out_[0] > bound || pocket_out_[1] > bound) return false;
  return true;
}

/// Can face f (in region X) join region `to` (Y) so that X and Y stay disks, X stays non-empty,
/// no boundary with a third region changes and no junction changes? (See the file comment.)
bool Smoother::can_move(FaceHandle f, int to, int a, int b) const {
  const int from = label(f);
  if (size_[std::size_t(from)] <= 1) return false;
  HalfedgeHandle h[3];
  h[0] = mesh_.halfedge_handle(f);
  h[1] = mesh_.next_halfedge_handle(h[0]);
  h[2] = mesh_.next_halfedge_handle(h[1]);
  // Edge i is h[i] (indices mod 3); the vertex opposite to it is to(h[i + 1]).
  bool edge_to[3], edge_from[3];
  for (int i = 0; i < 3; ++i) {
    const int l = label(mesh_.opposite_face_handle(h[i]));
    if (l != a && l != b) return false;  // mesh boundary or a third region
    edge_to[i] = l == to;
    edge_from[i] = l == from;
  }
  bool vertex_to[3], vertex_from[3];
  for (int i = 0; i < 3; ++i) {
    const VertexHandle v = mesh_.to_vertex_handle(h[i]);
    bool has_to = false, has_from = false, other = mesh_.is_boundary(v);
    int runs = 0;
    bool previous = false, first = false;
    int k = 0;
    for (auto g : mesh_.voh_range(v)) {
      const FaceHandle face = mesh_.face_handle(g);
      const int l = label(face);
      const bool in_from = face.is_valid() && face != f && l == from;
      has_to |= l == to;
      has_from |= in_from;
      other |= face.is_valid() && l != a && l != b;
      if (k == 0) first = in_from;
      if (in_from && !previous && k > 0) ++runs;
      previous = in_from;
      ++k;
    }
    if (first && !previous) ++runs;                    // a run starting at the first face (cyclic)
    if (runs > 1) return false;                        // the rest of X would be pinched at v
    if (other && !(has_to && has_from)) return false;  // a junction's regions would change
    // Indexed by the edge opposite to the vertex: to(h[i]) is opposite to edge h[i + 2].
    vertex_to[(i + 2) % 3] = has_to;
    vertex_from[(i + 2) % 3] = has_from;
  }
  auto one_arc = [](const bool* edge_in, const bool* vertex_in) {
    const int n = int(edge_in[0]) + int(edge_in[1]) + int(edge_in[2]);
    if (n == 2) return true;
    if (n != 1) return false;
    for (int j = 0; j < 3; ++j)
      if (edge_in[j]) return !vertex_in[j];
    return false;
  };
  return one_arc(edge_to, vertex_to) && one_arc(edge_from, vertex_from);
}

void Smoother::move(FaceHandle f, int to) {
  int& l = labels_[std::size_t(f.idx())];
  moved_.emplace_back(f.idx(), l);
  --size_[std::size_t(l)];
  ++size_[std::size_t(to)];
  l = to;
}

void Smoother::undo() {
  for (auto it = moved_.rbegin(); it != moved_.rend(); ++it) {
    int& l = labels_[std::size_t(it->first)];
    --size_[std::size_t(l)];
    ++size_[std::size_t(it->second)];
    l = it->second;
  }
  moved_.clear();
}

bool Smoother::try_segment(Segment& s) {
  s.version_a = version_[std::size_t(s.a)];
  s.version_b = version_[std::size_t(s.b)];
  if (s.path.size() < 2) return false;  // one edge is already the shortest path
  if (mesh_.from_vertex_handle(s.path.front()) == mesh_.to_vertex_handle(s.path.back()))
    return false;  // a loop through one junction
  next_epoch();
  for (HalfedgeHandle h : s.path) edge_s_[std::size_t(mesh_.edge_handle(h).idx())] = epoch_;
  if (options_.corridor > 0) mark_corridor(s);
  std::vector<HalfedgeHandle> path;
  double length = 0.0;
  if (!shortest_path(s, path, length)) return false;
  for (HalfedgeHandle h : path) edge_p_[std::size_t(mesh_.edge_handle(h).idx())] = epoch_;
  bool ok = collect_pockets(s, path);
  if (ok) {
    // Move the pocket faces, starting beside the old path; a face that cannot move yet is
    // tried again when a face around one of its vertices has moved.
    moved_.clear();
    std::queue<int> queue;
    for (int f : pocket_)
      for (auto h : mesh_.fh_range(FaceHandle(f)))
        if (edge_s_[std::size_t(mesh_.edge_handle(h).idx())] == epoch_) {
          queue.push(f);
          break;
        }
    std::size_t remaining = pocket_.size();
    while (!queue.empty() && remaining > 0) {
      const FaceHandle f(queue.front());
      queue.pop();
      const int to = face_target_[std::size_t(f.idx())];
      if (label(f) == to || !can_move(f, to, s.a, s.b)) continue;
      move(f, to);
      --remaining;
      for (auto v : mesh_.fv_range(f))
        for (auto g : mesh_.vf_range(v))
          if (face_pocket_[std::size_t(g.idx())] == epoch_ &&
              label(g) != face_target_[std::size_t(g.idx())])
            queue.push(g.idx());
    }
    ok = remaining == 0;
    // The new boundary must be exactly P: every P edge separates A and B, every other S edge
    // no longer does.
    for (std::size_t i = 0; ok && i < path.size(); ++i) ok = is_seam(mesh_.edge_handle(path[i]));
    for (std::size_t i = 0; ok && i < s.path.size(); ++i) {
      const EdgeHandle e = mesh_.edge_handle(s.path[i]);
      ok = edge_p_[std::size_t(e.idx())] == epoch_ || !is_seam(e);
    }
    if (!ok) undo();
  }
  if (!ok) {
    ++result_.rejected;
    return false;
  }
  result_.faces_moved += moved_.size();
  moved_.clear();
  ++result_.replacements;
  if (!s.straightened) ++result_.straightened;
  s.straightened = true;
  s.path = std::move(path);
  s.length = length;
  s.version_a = ++version_[std::size_t(s.a)];
  s.version_b = ++version_[std::size_t(s.b)];
  return true;
}

void Smoother::run_passes() {
  bool changed = true;
  for (int pass = 0; changed && pass < options_.max_passes; ++pass) {
    changed = false;
    ++result_.passes;
    for (Segment& s : segments_) {
      if (s.version_a == version_[std::size_t(s.a)] && s.version_b == version_[std::size_t(s.b)])
        continue;  // nothing changed around it since its last try
      changed |= try_segment(s);
    }
  }
}

SmoothSeamsResult Smoother::run() {
  int k = 0;
  for (int l : labels_) {
    if (l < 0) throw Error(ErrorCode::internal, "smooth_seams: unassigned face");
    k = std::max(k, l + 1);
  }
  size_.assign(std::size_t(k), 0);
  for (int l : labels_) ++size_[std::size_t(l)];
  if (only_) {
    listed_.assign(std::size_t(k), 0);
    for (int r : *only_)
      if (r >= 0 && r < k) listed_[std::size_t(r)] = 1;
  }
  version_.assign(std::size_t(k), 0);
  result_.length_before = seam_length(mesh_, labels_);
  const std::vector<int> original = labels_;
  find_segments();
  run_passes();
  // Exit check on the regions that changed (linear in the mesh): the local tests above keep them
  // disks, so this never fires; if it did (a bug), the input labels come back unchanged rather
  // than a segmentation that breaks the disk guarantee of every later stage.
  std::vector<int> changed_regions;
  std::vector<int> slot(std::size_t(k), -1);
  for (int r = 0; r < k; ++r)
    if (version_[std::size_t(r)] > 0) {
      slot[std::size_t(r)] = int(changed_regions.size());
      changed_regions.push_back(r);
    }
  if (!changed_regions.empty()) {
    std::vector<std::vector<int>> members(changed_regions.size());
    for (std::size_t f = 0; f < labels_.size(); ++f)
      if (slot[std::size_t(labels_[f])] >= 0)
        members[std::size_t(slot[std::size_t(labels_[f])])].push_back(int(f));
    FaceSetTopology topology(mesh_);
    for (std::size_t i = 0; i < members.size() && !result_.reverted; ++i)
      result_.reverted = !topology.is_disk(members[i]);
  }
  if (result_.reverted) {
    labels_ = original;
    result_.straightened = result_.replacements = result_.faces_moved = 0;
  }
  result_.length_after = seam_length(mesh_, labels_);
  return result_;
}

}  // namespace

double seam_length(const Mesh& mesh, const std::vector<int>& labels) {
  if (labels.size() != mesh.n_faces())
    throw Error(ErrorCode::internal, "seam_length: one label per face expected");
  double length = 0.0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    if (labels[std::size_t(mesh.face_handle(h).idx())] !=
        labels[std::size_t(mesh.opposite_face_handle(h).idx())])
      length += mesh.calc_edge_length(e);
  }
  return length;
}

SmoothSeamsResult smooth_seams(const Mesh& mesh, std::vector<int>& labels,
                               const SmoothSeamsOptions& options, const std::vector<int>* only) {
  if (options.max_passes < 1)
    throw Error(ErrorCode::invalid_option, "smooth_seams: max_passes must be at least 1 (got " +
                                               std::to_string(options.max_passes) + ")");
  if (!(options.min_gain >= 0.0 && options.min_gain < 1.0))
    throw Error(ErrorCode::invalid_option, "smooth_seams: min_gain must be in [0, 1)");
  if (!(options.max_strip_width >= 0.0))
    throw Error(ErrorCode::invalid_option, "smooth_seams: max_strip_width must be >= 0");
  if (options.corridor < 0)
    throw Error(ErrorCode::invalid_option, "smooth_seams: corridor must be >= 0");
  if (labels.size() != mesh.n_faces())
    throw Error(ErrorCode::internal, "smooth_seams: one label per face expected");
  Smoother smoother(mesh, labels, options, only);
  return smoother.run();
}

}  // namespace diskify
