/// \file split_charts.cpp
/// Distortion-bounded, overlap-free charts: flag, split, unwrap the new charts again (see
/// split_charts.hpp).

#include "diskify/split_charts.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "detail/chart_energy.hpp"
#include "detail/chart_split.hpp"
#include "detail/regions.hpp"
#include "diskify/dual_graph.hpp"
#include "diskify/error.hpp"
#include "diskify/merge.hpp"
#include "diskify/overlap.hpp"
#include "diskify/pack.hpp"
#include "diskify/smooth_seams.hpp"
#include "diskify/topology.hpp"
#include "diskify/voronoi.hpp"

namespace diskify {
namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;

using detail::FaceTerms;

/// What one pass over a chart's faces measures: its energy sums, and the faces that seed splits.
struct ChartMeasure : detail::ChartEnergy {
  double squeezed_area = 0.0;
  int worst_face = -1;    ///< the most distorted face (at the chart's best scale)
  int squeeze_face = -1;  ///< the most squeezed face
};

ChartMeasure measure_chart(Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, const int* faces, int nf,
                           const SplitChartsOptions& options, std::vector<FaceTerms>& terms) {
  ChartMeasure m;
  static_cast<detail::ChartEnergy&>(m) = detail::chart_energy(mesh, uv, faces, nf, terms);
  double worst = -1.0, tightest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < nf; ++i) {
    const FaceTerms& t = terms[i];
    if (!(t.area3 > m.tiny)) continue;
    const double excess = m.excess(t);
    if (excess > worst) {
      worst = excess;
      m.worst_face = faces[i];
    }
    if (m.area_uv > 0.0) {
      // Share of UV area over share of 3D area, without dividing by a tiny share.
      const double lhs = std::abs(t.area_uv) * m.area3, rhs = t.area3 * m.area_uv;
      if (lhs < options.squeeze_ratio * rhs) m.squeezed_area += t.area3;
      if (lhs < tightest * rhs) {
        tightest = lhs / rhs;
        m.squeeze_face = faces[i];
      }
    }
  }
  return m;
}

/// Whether the chart split_charts measured as `m` is squeezed (SplitChartsOptions::
/// split_squeezed, squeeze_fraction).
bool squeezed(const ChartMeasure& m, const SplitChartsOptions& options) {
  return options.split_squeezed && m.area3 > 0.0 && m.area_uv > 0.0 &&
         m.squeezed_area > options.squeeze_fraction * m.area3;
}

/// Whether a new map measured as `m` may stand: finite distortion within the bound, and not
/// squeezed (merge trials and pack splits keep a trial only then).
bool within_bound(const ChartMeasure& m, const SplitChartsOptions& options) {
  const double d = m.distortion();
  return std::isfinite(d) && d <= options.max_distortion && !squeezed(m, options);
}

/// The two sides of a two-cell farthest-point Voronoi split of `faces` (first sample
/// `first_face`, or one drawn from `seed` if -1; faces past the second cell go to side1);
/// false when a side is empty.
bool voronoi_halves(FpsVoronoi& voronoi, const std::vector<int>& faces, std::uint64_t seed,
                    int first_face, std::vector<int>& cell_of, std::vector<int>& side0,
                    std::vector<int>& side1) {
  voronoi.partition(faces, 2, seed, cell_of, first_face);
  side0.clear();
  side1.clear();
  for (std::size_t j = 0; j < faces.size(); ++j)
    (cell_of[j] == 0 ? side0 : side1).push_back(faces[j]);
  return !side0.empty() && !side1.empty();
}

/// smooth_seams between the charts `changed` only, its moves written back to face_region.
SmoothSeamsResult smooth_between(Mesh& mesh, const SmoothSeamsOptions& smooth,
                                 const std::vector<int>& changed) {
  auto region = face_region(mesh);
  std::vector<int> labels(mesh.n_faces());
  for (auto f : mesh.faces()) labels[std::size_t(f.idx())] = region[f];
  const SmoothSeamsResult sm = smooth_seams(mesh, labels, smooth, &changed);
  if (sm.replacements > 0)
    for (auto f : mesh.faces()) region[f] = labels[std::size_t(f.idx())];
  return sm;
}

/// The 3D length of the edges between the face sets a and b (b's faces are marked in `mark`,
/// a scratch array over the mesh's faces, and set back to `unmarked`).
double seam_between(const Mesh& mesh, const std::vector<int>& a, const std::vector<int>& b,
                    std::vector<int>& mark, int unmarked) {
  constexpr int kMarked = -3;
  for (int f : b) mark[f] = kMarked;
  double length = 0.0;
  for (int f : a)
    for (auto h : mesh.fh_range(FaceHandle(f))) {
      const FaceHandle o = mesh.opposite_face_handle(h);
      if (o.is_valid() && mark[o.idx()] == kMarked) length += mesh.calc_edge_length(h);
    }
  for (int f : b) mark[f] = unmarked;
  return length;
}

/// What a piece must flatten: the sum of |angle defect| over its interior vertices (every face
/// around them in the piece, none on the mesh boundary). The piece's faces are marked in `mark`
/// and set back to `unmarked`; `stamp` / `epoch` visit each vertex once.
double interior_curvature(const Mesh& mesh, const std::vector<int>& piece,
                          const std::vector<double>& defects, std::vector<int>& mark, int unmarked,
                          std::vector<int>& stamp, int& epoch) {
  constexpr int kMarked = -4;
  for (int f : piece) mark[f] = kMarked;
  ++epoch;
  double total = 0.0;
  for (int f : piece)
    for (auto v : mesh.fv_range(FaceHandle(f))) {
      if (stamp[v.idx()] == epoch) continue;
      stamp[v.idx()] = epoch;
      if (mesh.is_boundary(v)) continue;
      bool inside = true;
      for (auto g : mesh.vf_range(v))
        if (mark[g.idx()] != kMarked) {
          inside = false;
          break;
        }
      if (inside) total += std::abs(defects[v.idx()]);
    }
  for (int f : piece) mark[f] = unmarked;
  return total;
}

enum class Reason { distortion, overlap, squeeze };

struct Flagged {
  int region;
  int seed_face;
  Reason reason;
};

void check_options(const SplitChartsOptions& o) {
  auto bad = [](const std::string& what) { throw Error(ErrorCode::invalid_option, what); };
  if (!(o.max_distortion >= 0.0))
    bad("max_distortion must be >= 0 (got " + std::to_string(o.max_distortion) + ")");
  if (!(o.squeeze_ratio >= 0.0 && o.squeeze_ratio < 1.0))
    bad("squeeze ratio must be in [0, 1), got " + std::to_string(o.squeeze_ratio));
  if (!(o.squeeze_fraction >= 0.0 && o.squeeze_fraction < 1.0))
    bad("squeeze fraction must be in [0, 1), got " + std::to_string(o.squeeze_fraction));
  if (o.max_rounds < 0) bad("max_rounds must be >= 0, got " + std::to_string(o.max_rounds));
  if (!(o.merge_back >= 0.0 && o.merge_back <= 1.0))
    bad("merge_back must be in [0, 1], got " + std::to_string(o.merge_back));
  if (!(o.give_up >= 1.0)) bad("give_up must be >= 1, got " + std::to_string(o.give_up));
  if (!(o.through_seed >= 0.0) || !std::isfinite(o.through_seed))
    bad("through_seed must be a number >= 0, got " + std::to_string(o.through_seed));
  if (!(o.short_split >= 0.0) || !std::isfinite(o.short_split))
    bad("short_split must be a number >= 0, got " + std::to_string(o.short_split));
  if (!(o.short_split_progress >= 0.0) || !std::isfinite(o.short_split_progress))
    bad("short_split_progress must be a number >= 0, got " +
        std::to_string(o.short_split_progress));
}

/// A vertex of the seam between a chart c and its neighbour n: its UV in c and in n.
struct SeamPoint {
  int vertex;
  Vec2 in_c, in_n;
};

/// Moves chart c's corners (the faces `faces`) by the similarity (rotation, uniform scale and
/// translation: z -> a z + b, a and b complex) that best fits, in least squares, c's seam
/// vertices onto their UVs in the neighbouring chart n, and puts c's corners at seam vertices
/// exactly on n's. The two maps then meet along the seam: the start of a trial of their union.
void align_to_neighbour(const Mesh& mesh, OpenMesh::HProp<Vec2>& uv,
                        const OpenMesh::FProp<int>& region, const std::vector<int>& faces, int n,
                        std::vector<SeamPoint>& seam) {
  seam.clear();
  for (int f : faces)
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) {
      const HalfedgeHandle o = mesh.opposite_halfedge_handle(h);
      if (mesh.is_boundary(o) || region[mesh.face_handle(o)] != n) continue;
      // h runs from_vertex -> to_vertex inside c; o runs back inside n. uv[x] is the corner of
      // to_vertex(x) in face(x).
      seam.push_back({mesh.to_vertex_handle(h).idx(), uv[h], uv[mesh.prev_halfedge_handle(o)]});
      seam.push_back({mesh.from_vertex_handle(h).idx(), uv[mesh.prev_halfedge_handle(h)], uv[o]});
    }
  if (seam.size() < 2) return;
  std::sort(seam.begin(), seam.end(),
            [](const SeamPoint& x, const SeamPoint& y) { return x.vertex < y.vertex; });
  seam.erase(
      std::unique(seam.begin(), seam.end(),
                  [](const SeamPoint& x, const SeamPoint& y) { return x.vertex == y.vertex; }),
      seam.end());
  Vec2 pc(0.0, 0.0), pn(0.0, 0.0);
  for (const SeamPoint& s : seam) {
    pc += s.in_c;
    pn += s.in_n;
  }
  pc /= static_cast<double>(seam.size());
  pn /= static_cast<double>(seam.size());
  // a = sum conj(p) q / sum |p|^2 over the centred pairs (p in c, q in n).
  double re = 0.0, im = 0.0, norm = 0.0;
  for (const SeamPoint& s : seam) {
    const Vec2 p = s.in_c - pc, q = s.in_n - pn;
    re += p[0] * q[0] + p[1] * q[1];
    im += p[0] * q[1] - p[1] * q[0];
    norm += p[0] * p[0] + p[1] * p[1];
  }
  if (!(norm > 0.0)) return;
  re /= norm;
  im /= norm;
  auto move = [&](const Vec2& z) {
    const Vec2 p = z - pc;
    return Vec2(re * p[0] - im * p[1] + pn[0], im * p[0] + re * p[1] + pn[1]);
  };
  for (int f : faces)
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) {
      const int v = mesh.to_vertex_handle(h).idx();
      const auto at = std::lower_bound(seam.begin(), seam.end(), v,
                                       [](const SeamPoint& x, int w) { return x.vertex < w; });
      uv[h] = at != seam.end() && at->vertex == v ? at->in_n : move(uv[h]);
    }
}

/// merge_small_charts' trials unwrap at most this many times the mesh's faces in all: a guard,
/// not a limit on the shared meshes (their trials unwrap 0.1-2.5 x their faces, beast_quads the
/// most; a budget of 1 x left beast_quads at 59 charts instead of 41 and cow at 44 instead of
/// 31).
constexpr double kMergeBackWork = 4.0;
/// ... and never a union of more faces than this: a trial unwraps the whole union again, about
/// a second of slim at 250k faces, to save the seam of a piece that is small beside it
/// (stanford-bunny at midpoint level 2, 1.1M triangles: four pieces of 1.7k-8.6k faces merged
/// into charts of 240k, for 19.6 -> 24.8 s and cut length 9.56 -> 9.02). No trial on the shared
/// meshes is that large.
constexpr std::size_t kMergeBackMaxFaces = 50000;

/// SplitChartsOptions::merge_back: each chart under merge_back x the charts' total 3D area,
/// smallest first, joins the neighbour it shares the longest seam with (or, failing that, the
/// second longest) when their union is a disk whose new map is within the bound, does not
/// overlap and is not squeezed. A refused trial puts the two charts' corners back as they were.
/// `excluded` charts (still flagged) take no part. Region ids stay 0..k-1 throughout: a merged
/// chart's id goes to the chart with the last id. `distortion` and `area` follow the ids.
/// Returns the merges.
std::size_t merge_small_charts(Mesh& mesh, const ParameterizeOptions& param,
                               const SplitChartsOptions& options,
                               const detail::FacesByRegion& groups,
                               const std::vector<char>& excluded, std::vector<double>& distortion,
                               std::vector<double>& area, FaceSetTopology& topology,
                               std::vector<FaceTerms>& terms, ParameterizeResult& total) {
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const int k0 = groups.regions();
  std::vector<std::vector<int>> members(static_cast<std::size_t>(k0));
  double all = 0.0;
  for (int r = 0; r < k0; ++r) {
    members[r].assign(groups.faces.begin() + groups.start[r],
                      groups.faces.begin() + groups.start[r + 1]);
    all += area[r];
  }
  const double small = options.merge_back * all;
  std::vector<int> order;
  for (int r = 0; r < k0; ++r)
    if (!excluded[r] && area[r] < small) order.push_back(r);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area[a] < area[b]; });

  // Ids move as charts merge: cur[original id] (-1 once merged), original[current id].
  std::vector<int> cur(static_cast<std::size_t>(k0)), original(static_cast<std::size_t>(k0));
  for (int r = 0; r < k0; ++r) cur[r] = original[r] = r;
  std::vector<double> shared(static_cast<std::size_t>(k0), 0.0);
  std::vector<int> touched, one(1);
  std::vector<std::pair<double, int>> neighbours;
  std::vector<Vec2> saved;
  std::vector<SeamPoint> seam;
  // slim starts the union from the two maps joined (c's moved onto n's seam), when that start
  // has no triangle that is not positive; otherwise from the usual mean-value map.
  const bool warm = param.method == ParamMethod::slim;
  ParameterizeOptions trial = param;
  trial.warm_start = warm;
  auto relabel = [&](const std::vector<int>& faces, int id) {
    for (int f : faces) region[FaceHandle(f)] = id;
  };
  std::size_t merges = 0;
  // The trials' unwraps, in faces, stop at kMergeBackWork x the mesh's faces.
  const double budget = kMergeBackWork * static_cast<double>(mesh.n_faces());
  double work = 0.0;
  for (int c0 : order) {
    const int c = cur[c0];
    if (c < 0 || !(area[c] < small)) continue;
    touched.clear();
    for (int f : members[c])
      for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) {
        const FaceHandle g = mesh.opposite_face_handle(h);
        if (!g.is_valid()) continue;
        const int n = region[g];
        if (n == c || excluded[original[n]]) continue;
        if (shared[n] == 0.0) touched.push_back(n);
        shared[n] += mesh.calc_edge_length(mesh.edge_handle(h));
      }
    neighbours.clear();
    for (int n : touched) {
      neighbours.emplace_back(-shared[n], original[n]);  // longest seam first, then the lower id
      shared[n] = 0.0;
    }
    std::sort(neighbours.begin(), neighbours.end());
    for (std::size_t t = 0; t < std::min<std::size_t>(2, neighbours.size()); ++t) {
      const int n = cur[neighbours[t].second];
      const std::size_t size = members[n].size() + members[c].size();
      if (size > kMergeBackMaxFaces || work + static_cast<double>(size) > budget) continue;
      std::vector<int> joined = members[n];
      joined.insert(joined.end(), members[c].begin(), members[c].end());
      if (!topology.is_disk(joined)) continue;
      work += static_cast<double>(size);
      saved.clear();
      for (int f : joined)
        for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) saved.push_back(uv[h]);
      if (warm) align_to_neighbour(mesh, uv, region, members[c], n, seam);
      // The trial: c's faces to n, the last chart to c's id (ids stay 0..k-1).
      const int last = static_cast<int>(members.size()) - 1;
      if (n == last) {
        relabel(members[n], c);
      } else {
        relabel(members[c], n);
        if (c != last) relabel(members[last], c);
      }
      const int at = n == last ? c : n;
      one[0] = at;
      accumulate(total, parameterize_regions(mesh, trial, one));
      const ChartMeasure m =
          measure_chart(mesh, uv, joined.data(), static_cast<int>(joined.size()), options, terms);
      if (within_bound(m, options) && find_chart_overlaps(mesh, &one).empty()) {
        members[n] = std::move(joined);
        distortion[n] = m.distortion();
        area[n] = m.area3;
        cur[original[c]] = -1;
        if (c != last) {
          members[c] = std::move(members[last]);
          distortion[c] = distortion[last];
          area[c] = area[last];
          original[c] = original[last];
          cur[original[c]] = c;
        }
        members.pop_back();
        distortion.pop_back();
        area.pop_back();
        original.pop_back();
        ++merges;
        break;
      }
      if (n == last) {
        relabel(members[n], n);
      } else {
        if (c != last) relabel(members[last], last);
        relabel(members[c], c);
      }
      std::size_t i = 0;
      for (int f : joined)
        for (HalfedgeHandle h : mesh.fh_range(FaceHandle(f))) uv[h] = saved[i++];
    }
  }
  return merges;
}

}  // namespace

std::size_t unwrap_without_overlap(Mesh& mesh, const ParameterizeOptions& param,
                                   const std::vector<int>& regions, ParameterizeResult& total) {
  if (regions.empty()) return 0;
  std::vector<int> redo = regions;
  if (param.method == ParamMethod::slim) {
    ParameterizeOptions guarded = param;
    guarded.slim_guard = true;
    guarded.warm_start = false;  // the guard needs a bijective start
    accumulate(total, parameterize_regions(mesh, guarded, redo));
    redo.clear();
    for (const ChartOverlap& o : find_chart_overlaps(mesh, &regions)) redo.push_back(o.region);
  }
  if (!redo.empty()) {
    ParameterizeOptions start = param;
    start.method = param.method == ParamMethod::slim || param.method == ParamMethod::arap
                       ? ParamMethod::mvc
                       : ParamMethod::tutte;
    if (start.boundary == BoundaryShape::square) start.boundary = BoundaryShape::circle;
    accumulate(total, parameterize_regions(mesh, start, redo));
  }
  return regions.size();
}

std::vector<double> chart_distortions(Mesh& mesh) {
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  const detail::FacesByRegion groups = detail::group_faces_by_region(mesh, region);
  std::vector<double> out(static_cast<std::size_t>(groups.regions()));
  std::vector<FaceTerms> terms;
  const SplitChartsOptions defaults;
  for (int r = 0; r < groups.regions(); ++r)
    out[r] = measure_chart(mesh, uv, groups.faces.data() + groups.start[r],
                           groups.start[r + 1] - groups.start[r], defaults, terms)
                 .distortion();
  return out;
}

ParameterizeOptions split_unwrap_options(const ParameterizeOptions& param,
                                         const SplitChartsOptions& options) {
  ParameterizeOptions o = param;
  const double bound = options.give_up * options.max_distortion;
  if (param.method == ParamMethod::slim && options.max_rounds > 0 && std::isfinite(bound))
    o.slim_give_up = bound;
  return o;
}

SplitChartsResult split_charts(Mesh& mesh, const ParameterizeOptions& param,
                               const SplitChartsOptions& options,
                               const std::vector<int>& given_up) {
  check_options(options);
  SplitChartsResult result;
  ParameterizeOptions redo = param;
  redo.warm_start = options.warm_start;
  const ParameterizeOptions hasty_redo = split_unwrap_options(redo, options);
  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  std::unique_ptr<DualGraph> dual;
  std::unique_ptr<FpsVoronoi> voronoi;
  std::unique_ptr<detail::ChartDijkstra> dijkstra;
  FaceSetTopology topology(mesh);
  std::vector<FaceTerms> terms;
  std::vector<int> labels, cell_of;
  std::vector<double> distortion;
  // Per chart: the distortion of the chart it was split from, if that split was the short one
  // (SplitChartsOptions::short_split), else 0.
  std::vector<double> short_parent;
  // The mesh's angle defects, for the split through the seed (built with the dual graph).
  std::vector<double> defects;
  std::vector<int> vertex_stamp;
  int vertex_epoch = 0;

  detail::FacesByRegion groups = detail::group_faces_by_region(mesh, region);
  int k = groups.regions();
  std::vector<int> check(static_cast<std::size_t>(k));
  for (int r = 0; r < k; ++r) check[r] = r;
  distortion.assign(static_cast<std::size_t>(k), 0.0);
  std::vector<double> area(static_cast<std::size_t>(k), 0.0);
  std::vector<char> hasty(static_cast<std::size_t>(k), 0);  // optimization stopped early
  for (int r : given_up)
    if (r >= 0 && r < k) hasty[r] = 1;
  result.given_up = given_up.size();

  // Flags the charts of `check` (measured from the current UVs), in increasing id order.
  auto flag = [&]() {
    std::vector<Flagged> flagged;
    std::vector<ChartOverlap> overlaps;
    if (options.split_overlaps) overlaps = find_chart_overlaps(mesh, &check);
    // An overlapping chart within the distortion bound is first unwrapped again without
    // overlap (guarded, with the boundary barrier); it is split only if that map still fails.
    if (!overlaps.empty() && param.method == ParamMethod::slim) {
      std::vector<int> within;
      for (const ChartOverlap& ov : overlaps) {
        const int r = ov.region;
        const ChartMeasure m = measure_chart(mesh, uv, groups.faces.data() + groups.start[r],
                                             groups.start[r + 1] - groups.start[r], options, terms);
        if (m.distortion() <= options.max_distortion) within.push_back(r);
      }
      if (!within.empty()) {
        result.guarded_overlaps +=
            unwrap_without_overlap(mesh, param, within, result.parameterization);
        for (int r : within) hasty[r] = 0;  // optimized to the end, guarded
        overlaps = find_chart_overlaps(mesh, &check);
      }
    }
    std::size_t o = 0;
    std::vector<int> sorted = check;
    std::sort(sorted.begin(), sorted.end());
    for (int r : sorted) {
      const int* faces = groups.faces.data() + groups.start[r];
      const int nf = groups.start[r + 1] - groups.start[r];
      const ChartMeasure m = measure_chart(mesh, uv, faces, nf, options, terms);
      distortion[r] = m.distortion();
      area[r] = m.area3;
      while (o < overlaps.size() && overlaps[o].region < r) ++o;
      if (o < overlaps.size() && overlaps[o].region == r) {
        flagged.push_back({r, overlaps[o].face, Reason::overlap});
      } else if (squeezed(m, options)) {
        flagged.push_back({r, m.squeeze_face, Reason::squeeze});
      } else if (distortion[r] > options.max_distortion && m.worst_face >= 0) {
        flagged.push_back({r, m.worst_face, Reason::distortion});
      }
    }
    return flagged;
  };

  std::vector<Flagged> flagged = flag(), stuck;
  while (!flagged.empty() && static_cast<int>(result.rounds) < options.max_rounds) {
    if (!dual) {
      dual = std::make_unique<DualGraph>(build_dual_graph(mesh, Metric::geodesic));
      voronoi = std::make_unique<FpsVoronoi>(*dual);
      dijkstra = std::make_unique<detail::ChartDijkstra>(*dual);
      if (options.through_seed > 0.0) {
        defects = angle_defects(mesh);
        vertex_stamp.assign(mesh.n_vertices(), -1);
      }
    }
    labels.resize(mesh.n_faces());
    std::vector<int> changed;
    int splits = 0;
    for (const Flagged& fl : flagged) {
      const int r = fl.region;
      std::vector<int> faces(groups.faces.begin() + groups.start[r],
                             groups.faces.begin() + groups.start[r + 1]);
      if (faces.size() < 2) {  // a single triangle is the smallest disk
        stuck.push_back(fl);
        continue;
      }
      // Candidate splits in two, in order: along the boundary from the seed; a farthest-point
      // Voronoi split whose first sample is the seed; three random Voronoi splits. The first
      // whose two sides are both disks is taken; if none is, the first candidate's sides are
      // refined into disks by two-sample Voronoi splits (Algorithm 1 with k = 2). A distortion
      // split whose boundary split gives disks may take the split through the seed or the short
      // split instead (below).
      std::vector<int> side0, side1, first0, first1, through0, through1, trial0, trial1;
      auto sides_from_labels = [&](std::vector<int>& s0, std::vector<int>& s1) {
        s0.clear();
        s1.clear();
        for (int f : faces) (labels[f] == -2 ? s1 : s0).push_back(f);
        return !s0.empty() && !s1.empty();
      };
      auto sides_from_voronoi = [&](std::uint64_t seed, int first) {
        return voronoi_halves(*voronoi, faces, seed, first, cell_of, side0, side1);
      };
      bool found = false, have_first = false;
      for (int f : faces) labels[f] = r;
      if (detail::split_along_boundary(mesh, region, r, faces, fl.seed_face, -2, *dijkstra,
                                       labels) &&
          sides_from_labels(side0, side1)) {
        found = topology.is_disk(side0) && topology.is_disk(side1);
        first0 = side0;
        first1 = side1;
        have_first = true;
      }
      const std::uint64_t base = options.seed ^ (0x9E3779B97F4A7C15ull * (result.rounds + 1)) ^
                                 (0xBF58476D1CE4E5B9ull * static_cast<std::uint64_t>(r));
      // The split through the seed (distortion splits only, SplitChartsOptions::through_seed):
      // every face to the nearer of the seed and one of its neighbours, so the border crosses
      // the chart through the seed. Of the seed's neighbours, the one whose sides are disks
      // and leave the least interior curvature in the more curved side; taken if that is
      // clearly less than the boundary split leaves.
      if (found && options.through_seed > 0.0 && fl.reason == Reason::distortion) {
        auto curvature = [&](const std::vector<int>& piece) {
          return interior_curvature(mesh, piece, defects, labels, r, vertex_stamp, vertex_epoch);
        };
        auto in_chart = [&](int f) { return region[FaceHandle(f)] == r; };
        double best = std::numeric_limits<double>::infinity();
        for (auto h : mesh.fh_range(FaceHandle(fl.seed_face))) {
          const FaceHandle next = mesh.opposite_face_handle(h);
          if (!next.is_valid() || region[next] != r) continue;
          dijkstra->run({{fl.seed_face, 0}, {next.idx(), 1}}, in_chart);
          trial0.clear();
          trial1.clear();
          for (int f : faces) (dijkstra->side(f) == 1 ? trial1 : trial0).push_back(f);
          if (trial0.empty() || trial1.empty() || !topology.is_disk(trial0) ||
              !topology.is_disk(trial1))
            continue;
          const double left = std::max(curvature(trial0), curvature(trial1));
          if (left < best) {
            best = left;
            through0.swap(trial0);
            through1.swap(trial1);
          }
        }
        if (std::isfinite(best) &&
            best < options.through_seed * std::max(curvature(first0), curvature(first1))) {
          first0.swap(through0);
          first1.swap(through1);
        }
      }
      // The short split (distortion splits only): the seeded Voronoi split instead, if both its
      // sides are disks and its seam is much shorter. Not in the last round (no later round could
      // split a piece whose bisector missed the distortion), nor for a piece of a short split that
      // did not bring the distortion down enough (SplitChartsOptions::short_split_progress).
      bool short_taken = false;
      const bool short_allowed =
          fl.reason == Reason::distortion &&
          static_cast<int>(result.rounds) + 1 < options.max_rounds &&
          (r >= static_cast<int>(short_parent.size()) || short_parent[r] == 0.0 ||
           distortion[r] <= options.short_split_progress * short_parent[r]);
      if (found && options.short_split > 0.0 && short_allowed &&
          sides_from_voronoi(base, fl.seed_face) && topology.is_disk(side0) &&
          topology.is_disk(side1) &&
          seam_between(mesh, side0, side1, labels, r) <
              options.short_split * seam_between(mesh, first0, first1, labels, r)) {
        first0.swap(side0);
        first1.swap(side1);
        short_taken = true;
      }
      if (found) {  // the split chosen above; first0 / first1 are not needed again
        side0 = std::move(first0);
        side1 = std::move(first1);
      }
      for (int attempt = 0; attempt < 4 && !found; ++attempt) {
        if (!sides_from_voronoi(base + static_cast<std::uint64_t>(attempt),
                                attempt == 0 ? fl.seed_face : -1))
          continue;
        if (!have_first) {
          first0 = side0;
          first1 = side1;
          have_first = true;
        }
        found = topology.is_disk(side0) && topology.is_disk(side1);
      }
      if (!have_first) {  // cannot be split
        stuck.push_back(fl);
        continue;
      }
      if (!found) {
        side0 = std::move(first0);
        side1 = std::move(first1);
      }
      // Pieces, and whether each is already known to be a disk (both sides of a found split).
      std::deque<std::pair<std::vector<int>, bool>> queue;
      queue.emplace_back(std::move(side0), found);
      queue.emplace_back(std::move(side1), found);
      bool kept = false;
      std::uint64_t refine_seed = base ^ 0xD1B54A32D192ED03ull;
      while (!queue.empty()) {
        auto [piece, disk] = std::move(queue.front());
        queue.pop_front();
        if (!disk && !topology.is_disk(piece)) {
          refine_seed = refine_seed * 6364136223846793005ull + 1442695040888963407ull;
          const VoronoiResult vr = voronoi->partition(piece, 2, refine_seed, cell_of);
          std::vector<std::vector<int>> cells(static_cast<std::size_t>(vr.cells));
          for (std::size_t j = 0; j < piece.size(); ++j) cells[cell_of[j]].push_back(piece[j]);
          for (auto& c : cells) queue.emplace_back(std::move(c), false);
          continue;
        }
        const int id = kept ? k++ : r;
        kept = true;
        if (short_parent.size() <= static_cast<std::size_t>(id)) short_parent.resize(id + 1, 0.0);
        short_parent[id] = short_taken ? distortion[r] : 0.0;
        for (int f : piece) region[FaceHandle(f)] = id;
        changed.push_back(id);
      }
      ++splits;
      switch (fl.reason) {
        case Reason::distortion:
          ++result.distortion_splits;
          break;
        case Reason::overlap:
          ++result.overlap_splits;
          break;
        case Reason::squeeze:
          ++result.squeeze_splits;
          break;
      }
    }
    if (splits == 0) break;
    ++result.rounds;
    if (options.smooth_seams) {
      const SmoothSeamsResult sm = smooth_between(mesh, options.smooth, changed);
      result.smoothed_segments += sm.straightened;
      result.smoothed_length += sm.length_before - sm.length_after;
    }
    groups = detail::group_faces_by_region(mesh, region);
    distortion.resize(static_cast<std::size_t>(k), 0.0);
    area.resize(static_cast<std::size_t>(k), 0.0);
    std::sort(changed.begin(), changed.end());
    hasty.resize(static_cast<std::size_t>(k), 0);
    const ParameterizeResult unwrapped = parameterize_regions(
        mesh, static_cast<int>(result.rounds) < options.max_rounds ? hasty_redo : redo, changed);
    accumulate(result.parameterization, unwrapped);
    for (int r : changed) hasty[r] = 0;
    for (int r : unwrapped.slim_given_up) hasty[r] = 1;
    result.given_up += unwrapped.slim_given_up.size();
    check = changed;
    flagged = flag();
  }

  // Charts that stopped early and were not split after all (they could not be, or their map
  // came within the bound): optimized on from where they stopped, and flagged again.
  std::vector<int> unfinished;
  for (int r = 0; r < k; ++r)
    if (hasty[r]) unfinished.push_back(r);
  if (!unfinished.empty()) {
    ParameterizeOptions finish = param;
    finish.warm_start = true;
    accumulate(result.parameterization, parameterize_regions(mesh, finish, unfinished));
    result.finished = unfinished.size();
    auto unfinished_flag = [&](const Flagged& fl) { return hasty[fl.region] != 0; };
    flagged.erase(std::remove_if(flagged.begin(), flagged.end(), unfinished_flag), flagged.end());
    stuck.erase(std::remove_if(stuck.begin(), stuck.end(), unfinished_flag), stuck.end());
    check = unfinished;
    const std::vector<Flagged> again = flag();
    flagged.insert(flagged.end(), again.begin(), again.end());
  }

  // What is left: charts still flagged, and charts that could not be split. Overlapping ones
  // are unwrapped again without overlap.
  flagged.insert(flagged.end(), stuck.begin(), stuck.end());
  std::vector<int> fallback;
  for (const Flagged& fl : flagged) {
    switch (fl.reason) {
      case Reason::distortion:
        ++result.remaining_distorted;
        break;
      case Reason::overlap:
        ++result.remaining_overlaps;
        fallback.push_back(fl.region);
        break;
      case Reason::squeeze:
        ++result.remaining_squeezed;
        break;
    }
  }
  if (!fallback.empty()) {
    std::sort(fallback.begin(), fallback.end());
    result.overlap_fallbacks =
        unwrap_without_overlap(mesh, param, fallback, result.parameterization);
    for (int r : fallback) {
      const int* faces = groups.faces.data() + groups.start[r];
      distortion[r] =
          measure_chart(mesh, uv, faces, groups.start[r + 1] - groups.start[r], options, terms)
              .distortion();
    }
  }
  // Small charts the rounds left (SplitChartsOptions::merge_back) join a neighbour where the
  // union stays within the bound. Charts still flagged take no part.
  if (options.merge_back > 0.0 && result.rounds > 0 && std::isfinite(options.max_distortion)) {
    std::vector<char> excluded(static_cast<std::size_t>(k), 0);
    for (const Flagged& fl : flagged) excluded[fl.region] = 1;
    result.merged_back = merge_small_charts(mesh, param, options, groups, excluded, distortion,
                                            area, topology, terms, result.parameterization);
    k -= static_cast<int>(result.merged_back);
  }
  result.charts = static_cast<std::size_t>(k);
  double total = 0.0, weighted = 0.0;
  for (int r = 0; r < k; ++r) {
    result.max_chart_distortion = std::max(result.max_chart_distortion, distortion[r]);
    if (std::isfinite(distortion[r])) {
      weighted += area[r] * distortion[r];
      total += area[r];
    }
  }
  result.mean_chart_distortion = total > 0.0 ? weighted / total : 0.0;
  count_uv_triangles(mesh, result.parameterization);  // the final UVs' counts
  return result;
}

namespace {

/// A chart's principal axis (of its faces' UV centroids, weighted by UV area) and its extent
/// along it, and the face whose centroid lies farthest back along it.
struct ChartAxis {
  double extent = 0.0;
  int end_face = -1;
};

ChartAxis chart_axis(const Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, const int* faces, int nf) {
  double w = 0.0, mx = 0.0, my = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (int i = 0; i < nf; ++i) {
    Vec2 p[3];
    int j = 0;
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) p[j++] = uv[h];
    const double a = 0.5 * std::abs((p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) -
                                    (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]));
    const Vec2 c = (p[0] + p[1] + p[2]) / 3.0;
    w += a;
    mx += a * c[0];
    my += a * c[1];
    sxx += a * c[0] * c[0];
    sxy += a * c[0] * c[1];
    syy += a * c[1] * c[1];
  }
  ChartAxis out;
  if (!(w > 0.0)) return out;
  mx /= w;
  my /= w;
  const double cxx = sxx / w - mx * mx, cxy = sxy / w - mx * my, cyy = syy / w - my * my;
  const double angle = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
  const double ux = std::cos(angle), uy = std::sin(angle);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, back = lo;
  for (int i = 0; i < nf; ++i) {
    double sum = 0.0;
    for (HalfedgeHandle h : mesh.fh_range(FaceHandle(faces[i]))) {
      const double t = ux * uv[h][0] + uy * uv[h][1];
      lo = std::min(lo, t);
      hi = std::max(hi, t);
      sum += t;
    }
    if (sum < back) {
      back = sum;
      out.end_face = faces[i];
    }
  }
  out.extent = hi - lo;
  return out;
}

}  // namespace

void check_pack_split_options(const PackSplitOptions& options) {
  if (!(options.target >= 0.0 && options.target <= 1.0))
    throw Error(ErrorCode::invalid_option, "pack split target must be in [0, 1]");
  if (options.max_splits < 0 || options.max_refused < 0 || options.max_faces < 0)
    throw Error(ErrorCode::invalid_option, "pack split counts must be >= 0");
  if (!(options.min_gain >= 0.0))
    throw Error(ErrorCode::invalid_option, "pack split min_gain must be >= 0");
}

PackResult pack_with_splits(Mesh& mesh, const ParameterizeOptions& param,
                            const SplitChartsOptions& split, const PackOptions& pack_options,
                            const PackSplitOptions& options, PackSplitResult& result) {
  check_pack_split_options(options);
  result = PackSplitResult{};
  PackResult packed = pack(mesh, pack_options);
  result.utilization_before = packed.utilization;
  // The grid packing has no common scale to gain on.
  if (!(options.target > 0.0) || pack_options.method == PackMethod::grid) return packed;

  auto region = face_region(mesh);
  auto uv = halfedge_uv(mesh);
  std::unique_ptr<DualGraph> dual;
  std::unique_ptr<FpsVoronoi> voronoi;
  FaceSetTopology topology(mesh);
  std::vector<FaceTerms> terms;
  std::vector<int> cell_of, side0, side1;
  std::vector<char> refused;
  std::vector<Vec2> saved;
  int refusals = 0;
  while (packed.utilization < options.target &&
         static_cast<int>(result.kept) < options.max_splits && refusals < options.max_refused) {
    const detail::FacesByRegion groups = detail::group_faces_by_region(mesh, region);
    const int k = groups.regions();
    refused.resize(static_cast<std::size_t>(k), 0);
    // After packing every chart has the same texel density: the longest one limits the scale.
    int chart = -1;
    ChartAxis axis;
    for (int r = 0; r < k; ++r) {
      const int nf = groups.start[r + 1] - groups.start[r];
      if (refused[r] || nf < 2 || nf > options.max_faces) continue;
      const ChartAxis a = chart_axis(mesh, uv, groups.faces.data() + groups.start[r], nf);
      if (a.end_face >= 0 && a.extent > axis.extent) {
        axis = a;
        chart = r;
      }
    }
    if (chart < 0) break;
    const std::vector<int> faces(groups.faces.begin() + groups.start[chart],
                                 groups.faces.begin() + groups.start[chart + 1]);
    if (!dual) {
      dual = std::make_unique<DualGraph>(build_dual_graph(mesh, Metric::geodesic));
      voronoi = std::make_unique<FpsVoronoi>(*dual);
    }
    ++result.trials;
    auto refuse = [&]() {
      refused[chart] = 1;
      ++refusals;
    };
    if (!voronoi_halves(*voronoi, faces, split.seed ^ (0x94D049BB133111EBull * result.trials),
                        axis.end_face, cell_of, side0, side1) ||
        !topology.is_disk(side0) || !topology.is_disk(side1)) {
      refuse();
      continue;
    }
    saved.resize(mesh.n_halfedges());
    for (HalfedgeHandle h : mesh.halfedges()) saved[std::size_t(h.idx())] = uv[h];
    const PackResult before = packed;
    for (int f : side1) region[FaceHandle(f)] = k;
    const std::vector<int> changed = {chart, k};
    if (split.smooth_seams) smooth_between(mesh, split.smooth, changed);
    accumulate(result.parameterization, parameterize_regions(mesh, param, changed));
    bool ok = true;
    for (int r : changed) {
      std::vector<int>& side = r == chart ? side0 : side1;
      side.clear();
      for (int f : faces)
        if (region[FaceHandle(f)] == r) side.push_back(f);
      if (side.empty()) {  // smooth_seams keeps every region, so not expected
        ok = false;
        continue;
      }
      const ChartMeasure m =
          measure_chart(mesh, uv, side.data(), static_cast<int>(side.size()), split, terms);
      ok = ok && within_bound(m, split);
    }
    ok = ok && find_chart_overlaps(mesh, &changed).empty();
    if (ok) {
      try {
        // The utilization is the scale squared times the charts' 3D area: the gain asked
        // for is a scale, and a packing that does not reach it stops after one try.
        PackResult now;
        ok = pack_at_least(mesh, pack_options, before.scale * std::sqrt(1.0 + options.min_gain),
                           now);
        if (ok) packed = now;
      } catch (const Error& e) {
        if (e.code() != ErrorCode::invalid_option) throw;
        ok = false;  // the charts no longer fit the padding: keep the packing that did
      }
    }
    if (ok) {
      ++result.kept;
      continue;
    }
    for (int f : faces) region[FaceHandle(f)] = chart;
    for (HalfedgeHandle h : mesh.halfedges()) uv[h] = saved[std::size_t(h.idx())];
    packed = before;
    refuse();
  }
  return packed;
}

}  // namespace diskify
