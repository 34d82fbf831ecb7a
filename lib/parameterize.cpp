/// \file parameterize.cpp
/// Per-chart parameterization of every disk region (paper section 4.3): Tutte (uniform weights),
/// Floater's mean-value coordinates and harmonic (cotangent) maps with a fixed boundary, LSCM with
/// a free boundary, and ARAP local/global refinement.
///
/// Cost: faces are grouped by region with one counting sort; every per-region step (local
/// numbering, boundary walk, connectivity check, assembly, solve, UV write) touches only the
/// region's own faces, vertices and halfedges. Scratch arrays of mesh size are stamped with the
/// region id instead of being cleared, and per-chart buffers and solvers are reused, so many small
/// regions cost O(F) in total (plus the sparse factorizations, which are near-linear for these
/// planar systems). ARAP factors its Laplacian once per chart; an iteration is O(chart) plus one
/// pair of triangular solves.

#include "diskify/parameterize.hpp"

#include <Eigen/Core>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "detail/regions.hpp"
#include "diskify/error.hpp"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace diskify {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kPi = 0.5 * kTwoPi;
/// Ellipse and rounded boundaries: the longest axis at most this many times the shortest.
constexpr double kMaxEllipseAspect = 8.0;
/// Ellipse and rounded boundaries: chords per half curve in its arc-length table.
constexpr int kEllipseSamples = 512;
/// Rounded boundary: the curve x^4 + y^4 + e (x^2 + y^2) = 1 + e before its stretch. e = 0 is
/// the superellipse, whose curvature vanishes at the four axis points (there, three boundary
/// points are collinear to fourth order); e > 0 keeps the curvature >= 0.048 (half-width 1;
/// the unit circle has 1) while the curve still fills 91.8% of its bounding square (the
/// superellipse 92.7%, the ellipse pi / 4 = 78.5%).
constexpr double kRoundedEpsilon = 0.1;
/// Boundary edges shorter than this fraction of the loop's mean edge length are lengthened to it.
constexpr double kBoundaryEdgeFloor = 1e-3;
/// A UV triangle is degenerate when |signed area| <= kDegenerateRelArea * A, A = the sum of
/// |signed area| over the chart's UV triangles (about pi for a Tutte chart). With UVs of size ~1
/// the rounding error of a corner is ~1e-16, so such an area is at the level of rounding noise.
/// Flipped (signed area < 0) and degenerate are counted independently: a triangle can be both.
constexpr double kDegenerateRelArea = 1e-14;
/// Mean-value weights: edge lengths are floored at this fraction of the chart's mean edge length.
constexpr double kMvcEdgeFloor = 1e-12;
/// Mean-value weights: tan(angle / 2) is clamped to [kMvcTanMin, kMvcTanMax], so every weight is
/// positive (a zero angle, from a zero-length edge, would drop an edge) and finite (an angle of
/// pi, at a vertex on the segment between two neighbours). Non-degenerate angles are unchanged.
constexpr double kMvcTanMin = 1e-12;
constexpr double kMvcTanMax = 1e12;
/// Cotangents, LSCM and ARAP: a triangle's doubled area is floored at this fraction of its longest
/// edge squared (an angle of ~1e-12 rad). With one floored area per triangle the three floored
/// cotangents still satisfy cot a cot b + cot b cot c + cot c cot a >= 0, so the triangle's
/// stiffness stays positive semi-definite and no division is by zero.
constexpr double kDoubledAreaFloor = 1e-12;
/// ARAP: a global step that inverts a triangle is halved at most this many times.
constexpr int kArapMaxHalvings = 10;

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;
using UvMatrix = Eigen::Matrix<double, Eigen::Dynamic, 2>;

[[noreturn]] void not_a_disk(int region, const std::string& why) {
  throw Error(ErrorCode::topology,
              "region " + std::to_string(region) + " is not a disk (" + why + ")");
}

using detail::FacesByRegion;
using detail::group_faces_by_region;

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

/// The doubled area used for weights: floored at kDoubledAreaFloor x the longest edge squared
/// and at the smallest normal double, so it is > 0 whenever it is finite.
double floored_doubled_area(double doubled_area, double longest_squared) {
  return std::max(
      {doubled_area, kDoubledAreaFloor * longest_squared, std::numeric_limits<double>::min()});
}

/// One region in local numbering: the boundary loop is 0..nb-1 (the region lies to its left, so
/// it runs counter-clockwise around the chart), interior vertices are nb..n-1.
struct Chart {
  int region = 0;
  int nb = 0;
  std::vector<Vec3> points;                   ///< 3D position per local vertex
  std::vector<std::array<int, 3>> triangles;  ///< per region face: local corners, halfedge order
  std::vector<double> boundary_length;        ///< 3D length of boundary edge i -> i + 1 (mod nb)
  int n() const { return static_cast<int>(points.size()); }
};

/// Corners of a triangle in an isometric 2D frame: p0 at the origin, p1 on the +x axis, p2 at
/// y >= 0, so (x0, x1, x2) is counter-clockwise (or degenerate). Also gives the doubled area
/// (>= 0) and the longest edge squared.
void isometric_frame(const Vec3& p0, const Vec3& p1, const Vec3& p2, std::array<Vec2, 3>& x,
                     double& doubled_area, double& longest_squared) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const double l1 = e1.norm();
  doubled_area = OpenMesh::cross(e1, e2).norm();
  longest_squared = std::max({e1.sqrnorm(), e2.sqrnorm(), (p2 - p1).sqrnorm()});
  x[0] = Vec2(0, 0);
  if (l1 > 0) {
    x[1] = Vec2(l1, 0);
    x[2] = Vec2(OpenMesh::dot(e1, e2) / l1, doubled_area / l1);
  } else {
    x[1] = Vec2(0, 0);
    x[2] = Vec2(e2.norm(), 0);
  }
}

/// tan(angle / 2) for the angle between a and b (lengths la, lb), without trigonometric calls:
/// sin / (1 + cos) for an acute angle, (1 - cos) / sin for an obtuse one, so neither cancels.
/// 0 if a or b has length 0; +inf for an angle of exactly pi.
double tan_half_angle(const Vec3& a, const Vec3& b, double la, double lb) {
  const double ll = la * lb, dot = OpenMesh::dot(a, b), sine = OpenMesh::cross(a, b).norm();
  if (!(ll > 0.0)) return 0.0;
  return dot >= 0.0 ? sine / (ll + dot) : (ll - dot) / sine;
}

/// Cotangents of the corner angles of triangle (p0, p1, p2), from one floored doubled area.
std::array<double, 3> cotangents(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3* p[3] = {&p0, &p1, &p2};
  std::array<double, 3> dots{};
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = *p[(k + 1) % 3] - *p[k], b = *p[(k + 2) % 3] - *p[k];
    dots[k] = OpenMesh::dot(a, b);
    longest = std::max(longest, a.sqrnorm());
  }
  const double area = floored_doubled_area(OpenMesh::cross(p1 - p0, p2 - p0).norm(), longest);
  return {dots[0] / area, dots[1] / area, dots[2] / area};
}

/// An uninitialized, grow-only array for the factor storage. Large ones (>= 8 MiB) are 2 MiB
/// aligned and, on Linux, marked for transparent huge pages: with 4 KiB pages the first-touch
/// page faults of a 100 MB factor cost about as much as the factorization itself (measured on
/// this project's VM: 0.65 s instead of 1.05 s for a 200k-face mean-value chart).
template <class T>
class LargeArray {
 public:
  LargeArray() = default;
  LargeArray(const LargeArray&) = delete;
  LargeArray& operator=(const LargeArray&) = delete;
  ~LargeArray() { std::free(data_); }
  /// Makes room for n elements (the contents are lost when it grows).
  void reserve(std::size_t n) {
    if (n <= capacity_) return;
    std::free(data_);
    data_ = nullptr;
    capacity_ = 0;
    constexpr std::size_t kHuge = std::size_t(1) << 21, kLarge = std::size_t(1) << 23;
    std::size_t bytes = std::max<std::size_t>(n * sizeof(T), 1);
    if (bytes >= kLarge) {
      bytes = (bytes + kHuge - 1) / kHuge * kHuge;
      data_ = static_cast<T*>(std::aligned_alloc(kHuge, bytes));
#ifdef __linux__
      if (data_) madvise(data_, bytes, MADV_HUGEPAGE);  // a hint: if refused, only slower
#endif
    } else {
      data_ = static_cast<T*>(std::malloc(bytes));
    }
    if (!data_) throw std::bad_alloc();
    capacity_ = n;
  }
  T& operator[](std::size_t i) {
    return data_[i];
  }
  const T& operator[](std::size_t i) const {
    return data_[i];
  }

 private:
  T* data_ = nullptr;
  std::size_t capacity_ = 0;
};

/// Sparse A = L D U without pivoting, for a matrix whose nonzero pattern is symmetric (A_ij
/// stored iff A_ji stored) but whose values are not: L is unit lower triangular, U unit upper
/// with the pattern of L^T, D diagonal, after a symmetric AMD ordering of the pattern. The
/// up-looking algorithm of Davis's LDL (ACM TOMS 2005), generalized to unsymmetric values: row k
/// of L and column k of U solve triangular systems over the elimination-tree reach of row k.
/// Without pivoting this is stable for nonsingular M-matrices (every Schur complement is again
/// one, pivots stay positive), which mean-value systems are; a zero or non-finite pivot fails.
/// Eigen's SparseLU (COLAMD, partial pivoting) is about 3 times slower on these systems.
class SymmetricPatternLU {
 public:
  bool compute(const SparseMatrix& a) {
    n_ = static_cast<int>(a.rows());
    Eigen::AMDOrdering<int> amd;  // on the pattern of A + A^T
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p;
    amd(a, p);
    old_of_new_.resize(static_cast<std::size_t>(n_));
    new_of_old_.resize(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) old_of_new_[i] = p.indices()[i];
    for (int i = 0; i < n_; ++i) new_of_old_[old_of_new_[i]] = i;
    // C = P A P^T by columns (c_*) and by rows (r_*), with counting sorts; rows within a column
    // stay unsorted, which nothing below needs.
    c_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
    r_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (int j = 0; j < n_; ++j)
      for (SparseMatrix::InnerIterator it(a, j); it; ++it) {
        ++c_start_[new_of_old_[j] + 1];
        ++r_start_[new_of_old_[it.row()] + 1];
      }
    for (int k = 0; k < n_; ++k) {
      c_start_[k + 1] += c_start_[k];
      r_start_[k + 1] += r_start_[k];
    }
    const std::size_t nnz_a = static_cast<std::size_t>(c_start_[n_]);
    c_index_.resize(nnz_a);
    r_index_.resize(nnz_a);
    c_value_.resize(nnz_a);
    r_value_.resize(nnz_a);
    c_fill_.assign(c_start_.begin(), c_start_.end() - 1);
    r_fill_.assign(r_start_.begin(), r_start_.end() - 1);
    for (int j = 0; j < n_; ++j)
      for (SparseMatrix::InnerIterator it(a, j); it; ++it) {
        const int row = new_of_old_[it.row()], col = new_of_old_[j];
        c_index_[c_fill_[col]] = row;
        c_value_[c_fill_[col]++] = it.value();
        r_index_[r_fill_[row]] = col;
        r_value_[r_fill_[row]++] = it.value();
      }

    // Symbolic: elimination tree and column counts of L (ldl_symbolic).
    parent_.assign(static_cast<std::size_t>(n_), -1);
    flag_.assign(static_cast<std::size_t>(n_), -1);
    count_.assign(static_cast<std::size_t>(n_), 0);
    auto count_reach = [&](int i, int k) {
      for (; flag_[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++count_[i];
        flag_[i] = k;
      }
    };
    for (int k = 0; k < n_; ++k) {
      flag_[k] = k;
      for (int q = c_start_[k]; q < c_start_[k + 1]; ++q)
        if (c_index_[q] < k) count_reach(c_index_[q], k);
      for (int q = r_start_[k]; q < r_start_[k + 1]; ++q)
        if (r_index_[q] < k) count_reach(r_index_[q], k);
    }
    start_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (int k = 0; k < n_; ++k) start_[k + 1] = start_[k] + count_[k];
    const std::size_t nnz = static_cast<std::size_t>(start_[n_]);
    row_.reserve(nnz);     // uninitialized: every entry is written before it is read
    lu_.reserve(2 * nnz);  // (L_row,i, U_i,row) interleaved, in column i of L
    d_.assign(static_cast<std::size_t>(n_), 0.0);
    yz_.assign(2 * static_cast<std::size_t>(n_), 0.0);  // (column k of A, row k of A) scattered
    pattern_.resize(static_cast<std::size_t>(n_));
    std::fill(flag_.begin(), flag_.end(), -1);
    std::fill(count_.begin(), count_.end(), 0);

    // Numeric (ldl_numeric with two right-hand sides per row: L y = A(:k, k), U^T z = A(k, :k)).
    for (int k = 0; k < n_; ++k) {
      int top = n_;
      flag_[k] = k;
      auto reach = [&](int i) {  // pattern_[top..n) = reach of i, topologically ordered
        int len = 0;
        for (; flag_[i] != k; i = parent_[i]) {
          pattern_[len++] = i;
          flag_[i] = k;
        }
        while (len > 0) pattern_[--top] = pattern_[--len];
      };
      for (int q = c_start_[k]; q < c_start_[k + 1]; ++q) {  // column k of C: A(:k, k)
        const int i = c_index_[q];
        if (i > k) continue;
        yz_[2 * i] += c_value_[q];
        if (i < k) reach(i);
      }
      for (int q = r_start_[k]; q < r_start_[k + 1]; ++q) {  // row k of C: A(k, :k)
        const int i = r_index_[q];
        if (i >= k) continue;
        yz_[2 * i + 1] += r_value_[q];
        reach(i);
      }
      double dk = yz_[2 * k];
      yz_[2 * k] = 0.0;
      for (; top < n_; ++top) {
        const int i = pattern_[top];
        const double yi = yz_[2 * i], zi = yz_[2 * i + 1];
        yz_[2 * i] = 0.0;
        yz_[2 * i + 1] = 0.0;
        const int end = start_[i] + count_[i];
        for (int q = start_[i]; q < end; ++q) {
          double* t = &yz_[2 * static_cast<std::size_t>(row_[q])];
          t[0] -= lu_[2 * q] * yi;
          t[1] -= lu_[2 * q + 1] * zi;
        }
        const double l_ki = zi / d_[i], u_ik = yi / d_[i];
        dk -= l_ki * yi;
        row_[end] = k;
        lu_[2 * end] = l_ki;
        lu_[2 * end + 1] = u_ik;
        ++count_[i];
      }
      if (dk == 0.0 || !std::isfinite(dk)) return false;
      d_[k] = dk;
    }
    return true;
  }

  /// Overwrites b with A^-1 b, column by column.
  void solve(UvMatrix& b) {
    w_.resize(static_cast<std::size_t>(n_));
    for (Eigen::Index col = 0; col < b.cols(); ++col) {
      for (int k = 0; k < n_; ++k) w_[k] = b(old_of_new_[k], col);
      for (int j = 0; j < n_; ++j) {
        const double wj = w_[j];
        for (int q = start_[j]; q < start_[j + 1]; ++q) w_[row_[q]] -= lu_[2 * q] * wj;
      }
      for (int j = 0; j < n_; ++j) w_[j] /= d_[j];
      for (int j = n_ - 1; j >= 0; --j) {
        double s = w_[j];
        for (int q = start_[j]; q < start_[j + 1]; ++q) s -= lu_[2 * q + 1] * w_[row_[q]];
        w_[j] = s;
      }
      for (int k = 0; k < n_; ++k) b(old_of_new_[k], col) = w_[k];
    }
  }

 private:
  int n_ = 0;
  std::vector<int> old_of_new_, new_of_old_, parent_, flag_, count_, start_, pattern_;
  std::vector<int> c_start_, c_fill_, c_index_, r_start_, r_fill_, r_index_;
  std::vector<double> c_value_, r_value_, d_, yz_, w_;
  LargeArray<int> row_;
  LargeArray<double> lu_;
};

/// Buffers and solvers reused from chart to chart.
struct Workspace {
  Triplets triplets;
  SparseMatrix matrix;
  UvMatrix rhs, solution;
  Eigen::VectorXd rhs1, solution1;
  std::vector<double> diagonal, arc;
  std::vector<int> var;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  SymmetricPatternLU lu;
  // ARAP
  std::vector<std::array<Vec2, 3>> frames;
  std::vector<std::array<double, 3>> half_cot;  // weight of the edge opposite each corner
  std::vector<Vec2> rotation;                   // (cos, sin) per triangle
  std::vector<Vec2> next, trial;
  std::vector<char> positive;
  // ellipse boundary
  std::vector<int> adjacency_start, adjacency;
  int adjacency_chart = -1;
  std::vector<double> distance;
  std::vector<int> predecessor, sources;
};

// ------------------------------------------------------------------------------------------------
// Boundary

/// Arc length of every boundary vertex from vertex 0 (arc[nb] = total): boundary edges shorter
/// than kBoundaryEdgeFloor x the mean are lengthened to it; a loop of length 0 gets unit edges.
void boundary_arcs(const Chart& c, std::vector<double>& arc) {
  const std::size_t nb = c.boundary_length.size();
  double total = 0.0;
  for (double l : c.boundary_length) total += l;
  if (!std::isfinite(total))
    throw Error(ErrorCode::solver, "region " + std::to_string(c.region) +
                                       ": non-finite boundary length (bad coordinates)");
  const double floor = total > 0.0 ? kBoundaryEdgeFloor * total / static_cast<double>(nb) : 0.0;
  arc.resize(nb + 1);
  arc[0] = 0.0;
  for (std::size_t i = 0; i < nb; ++i) {
    const double l = total > 0.0 ? std::max(c.boundary_length[i], floor) : 1.0;
    arc[i + 1] = arc[i] + l;
  }
}

/// Point at perimeter parameter s in [0, 4] of [0,1]^2, counter-clockwise from (0,0); the
/// coordinate that is constant along a side is exactly 0 or 1.
Vec2 square_point(double s) {
  const int side = std::min(3, std::max(0, static_cast<int>(std::floor(s))));
  const double f = s - side;
  switch (side) {
    case 0:
      return Vec2(f, 0.0);
    case 1:
      return Vec2(1.0, f);
    case 2:
      return Vec2(1.0 - f, 1.0);
    default:
      return Vec2(0.0, 1.0 - f);
  }
}

/// Shortest edge-path lengths over the chart's edges from the `sources` (Dijkstra), into
/// ws.distance, with each vertex's predecessor in ws.predecessor (-1 at sources and unreached).
void edge_path_distances(const Chart& c, const std::vector<int>& sources, Workspace& ws) {
  const int n = c.n();
  if (ws.adjacency_start.size() != static_cast<std::size_t>(n) + 1 ||
      ws.adjacency_chart != c.region) {
    // Both directions of every triangle edge (an interior edge twice: harmless for Dijkstra).
    ws.adjacency_chart = c.region;
    ws.adjacency_start.assign(static_cast<std::size_t>(n) + 1, 0);
    for (const auto& t : c.triangles)
      for (int k = 0; k < 3; ++k) ws.adjacency_start[t[k] + 1] += 2;
    for (int v = 0; v < n; ++v) ws.adjacency_start[v + 1] += ws.adjacency_start[v];
    ws.adjacency.resize(static_cast<std::size_t>(ws.adjacency_start[n]));
    ws.var.assign(ws.adjacency_start.begin(), ws.adjacency_start.end() - 1);
    for (const auto& t : c.triangles)
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        ws.adjacency[ws.var[a]++] = b;
        ws.adjacency[ws.var[b]++] = a;
      }
  }
  ws.distance.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  ws.predecessor.assign(static_cast<std::size_t>(n), -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int s : sources) {
    ws.distance[s] = 0.0;
    queue.emplace(0.0, s);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > ws.distance[v]) continue;
    for (int e = ws.adjacency_start[v]; e < ws.adjacency_start[v + 1]; ++e) {
      const int w = ws.adjacency[e];
      const double nd = d + (c.points[w] - c.points[v]).norm();
      if (nd < ws.distance[w]) {
        ws.distance[w] = nd;
        ws.predecessor[w] = v;
        queue.emplace(nd, w);
      }
    }
  }
}

/// The vertex (boundary vertices only if `boundary_only`) farthest from the last sources of
/// edge_path_distances (ties: the first); -1 if none is reached at a positive distance.
int farthest_vertex(const Chart& c, const Workspace& ws, bool boundary_only) {
  int best = -1;
  const int end = boundary_only ? c.nb : c.n();
  for (int i = 0; i < end; ++i)
    if (std::isfinite(ws.distance[i]) && ws.distance[i] > 0.0 &&
        (best < 0 || ws.distance[i] > ws.distance[best]))
      best = i;
  return best;
}

/// Point at polar angle t of the rounded boundary's unit curve x^4 + y^4 + e (x^2 + y^2) = 1 + e
/// (e = kRoundedEpsilon): on the ray, u = r^2 solves g u^2 + e u = 1 + e with g = cos^4 + sin^4
/// in [1/2, 1], a quadratic with one positive root (written without cancellation).
Vec2 rounded_point(double t) {
  const double ct = std::cos(t), st = std::sin(t);
  const double g = ct * ct * ct * ct + st * st * st * st;
  const double e = kRoundedEpsilon;
  const double u = 2.0 * (1.0 + e) / (e + std::sqrt(e * e + 4.0 * g * (1.0 + e)));
  const double r = std::sqrt(u);
  return Vec2(r * ct, r * st);
}

/// Ellipse and rounded boundaries. The chart's length d: the longest of the edge paths between
/// boundary vertices that two sweeps find (from boundary vertex 0 to the farthest boundary
/// vertex A, from A to the farthest B); its width w: the largest edge-path distance of any
/// vertex from that A-B path. Aspect a / b = (d / 2) / w, clamped to [1, kMaxEllipseAspect]
/// (both are edge-path lengths, so the zigzag of mesh paths cancels out: a round disk gets ~1,
/// a 6:1 strip ~6). The curve, x in [-1, 1] and y in [-b, b]: the ellipse x^2 + (y / b)^2 = 1,
/// or the rounded curve (rounded_point) with y scaled by b. A goes to (1, 0) and B to (-1, 0);
/// the two boundary arcs between them go onto the two halves of the curve by arc length (each
/// its own). Both curves are strictly convex (positive curvature everywhere, which a stretch
/// keeps): no three boundary points are collinear, so no triangle collapses. Returns false (the
/// caller uses the circle) when the chart has no extent.
bool place_oval(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv) {
  const int nb = c.nb;
  if (nb < 3) return false;
  std::vector<int>& sources = ws.sources;
  sources.assign(1, 0);
  edge_path_distances(c, sources, ws);
  const int a_end = farthest_vertex(c, ws, true);
  if (a_end < 0) return false;
  sources.assign(1, a_end);
  edge_path_distances(c, sources, ws);
  const int b_end = farthest_vertex(c, ws, true);
  if (b_end < 0 || b_end == a_end) return false;
  const double length = ws.distance[b_end];
  sources.clear();
  for (int v = b_end; v >= 0; v = ws.predecessor[v]) sources.push_back(v);
  edge_path_distances(c, sources, ws);
  const int wide = farthest_vertex(c, ws, false);
  const double width = wide < 0 ? 0.0 : ws.distance[wide];
  if (!(length > 0.0) || !std::isfinite(length)) return false;
  const double aspect =
      width > 0.0 ? std::clamp(0.5 * length / width, 1.0, kMaxEllipseAspect) : kMaxEllipseAspect;
  const double b = 1.0 / aspect;
  const bool rounded = shape == BoundaryShape::rounded;
  auto curve = [&](double t) {  // t in [0, pi]: the upper half, from (1, 0) to (-1, 0)
    const Vec2 p = rounded ? rounded_point(t) : Vec2(std::cos(t), std::sin(t));
    return Vec2(p[0], b * p[1]);
  };

  // Chord lengths of the upper half, angle 0 .. pi, at kEllipseSamples steps.
  std::vector<double>& table = ws.distance;  // free again
  table.assign(static_cast<std::size_t>(kEllipseSamples) + 1, 0.0);
  const double step = kPi / kEllipseSamples;
  Vec2 previous = curve(0.0);
  for (int j = 1; j <= kEllipseSamples; ++j) {
    const Vec2 next = curve(j * step);
    table[j] = table[j - 1] + (next - previous).norm();
    previous = next;
  }
  auto half_point = [&](double fraction) {  // fraction of the half's length, in [0, 1]
    const double target = fraction * table[kEllipseSamples];
    const auto it = std::upper_bound(table.begin() + 1, table.end(), target);
    const int j = std::min(kEllipseSamples, static_cast<int>(it - table.begin()));
    const double span = table[j] - table[j - 1];
    const double w = span > 0.0 ? std::clamp((target - table[j - 1]) / span, 0.0, 1.0) : 0.0;
    return curve((j - 1 + w) * step);
  };

  boundary_arcs(c, ws.arc);
  const std::vector<double>& arc = ws.arc;
  const double total = arc[nb];
  auto along = [&](int i) {  // arc length from A, forward along the loop
    const double d = arc[i] - arc[a_end];
    return d >= 0.0 ? d : d + total;
  };
  const double upper = along(b_end);
  for (int i = 0; i < nb; ++i) {
    const double t = along(i);
    uv[i] = i == a_end   ? Vec2(1.0, 0.0)
            : t <= upper ? half_point(t / upper)
                         : -half_point((t - upper) / (total - upper));
  }
  return true;
}

/// Writes uv[0..nb) for the boundary loop: on the unit circle by arc length, or on the perimeter
/// of [0,1]^2 with corners at the boundary vertices closest to the arc-length quarters (the first
/// boundary vertex at (0,0); with 3 boundary vertices, 3 corners) and arc length in between.
void place_boundary(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv) {
  const int nb = c.nb;
  boundary_arcs(c, ws.arc);
  const std::vector<double>& arc = ws.arc;
  const double total = arc[nb];
  if ((shape == BoundaryShape::ellipse || shape == BoundaryShape::rounded) &&
      place_oval(c, shape, ws, uv))
    return;
  if (shape != BoundaryShape::square) {
    for (int i = 0; i < nb; ++i) {
      const double angle = kTwoPi * (arc[i] / total);
      uv[i] = Vec2(std::cos(angle), std::sin(angle));
    }
    return;
  }
  // Square: corner q (0 <= q < m) is boundary vertex corner[q], at perimeter parameter q.
  const int m = std::min(nb, 4);
  int corner[5] = {0, 0, 0, 0, nb};
  for (int q = 1; q < m; ++q) {
    const double target = 0.25 * q * total;
    const int lo = corner[q - 1] + 1, hi = nb - (m - q);  // keep room for the later corners
    int best = lo;
    for (int i = lo + 1; i <= hi; ++i)
      if (std::abs(arc[i] - target) < std::abs(arc[best] - target)) best = i;
    corner[q] = best;
  }
  corner[m] = nb;
  for (int q = 0; q < m; ++q) {
    const double s0 = q, s1 = q + 1 < m ? q + 1 : 4;
    const double a0 = arc[corner[q]], a1 = arc[corner[q + 1]];
    uv[corner[q]] = square_point(s0);
    for (int i = corner[q] + 1; i < corner[q + 1]; ++i)
      uv[i] = square_point(s0 + (s1 - s0) * (arc[i] - a0) / (a1 - a0));
  }
}

// ------------------------------------------------------------------------------------------------
// Fixed-boundary linear maps: Tutte, mean value, harmonic

enum class Weights { uniform, mean_value, cotangent };

/// Interior vertices i of the chart solve sum_j w_ij (u_i - u_j) = 0 with uv[0..nb) fixed.
/// Weights are gathered per triangle corner: uniform 1/2 per triangle edge (each edge at an
/// interior vertex has two triangles), mean value tan(a_i / 2) / |x_i - x_j| at corner i for its
/// two edges (Floater 2003, eq. 5.1), cotangent cot(c) / 2 for the edge opposite corner c.
/// Symmetric systems use sparse Cholesky (LDLT), mean value SymmetricPatternLU. Returns false (with
/// a reason) if a factorization or solve fails or gives non-finite values.
bool solve_fixed_boundary(const Chart& c, Weights weights, Workspace& ws, std::vector<Vec2>& uv,
                          std::string& why) {
  const int nb = c.nb, ni = c.n() - nb;
  if (ni == 0) return true;
  ws.triplets.clear();
  ws.triplets.reserve(12 * c.triangles.size() + static_cast<std::size_t>(ni));
  ws.diagonal.assign(static_cast<std::size_t>(ni), 0.0);
  ws.rhs.setZero(ni, 2);
  auto add = [&](int i, int j, double w) {  // w_ij (u_i - u_j) in the row of vertex i
    if (i < nb) return;
    const int row = i - nb;
    ws.diagonal[row] += w;
    if (j >= nb) {
      ws.triplets.emplace_back(row, j - nb, -w);
    } else {
      ws.rhs(row, 0) += w * uv[j][0];
      ws.rhs(row, 1) += w * uv[j][1];
    }
  };
  double edge_floor = 0.0;
  if (weights == Weights::mean_value) {
    double sum = 0.0;
    for (const auto& t : c.triangles)
      for (int k = 0; k < 3; ++k) sum += (c.points[t[(k + 1) % 3]] - c.points[t[k]]).norm();
    const double mean = sum / (3.0 * static_cast<double>(c.triangles.size()));
    edge_floor = kMvcEdgeFloor * (mean > 0.0 && std::isfinite(mean) ? mean : 1.0);
  }
  for (const auto& t : c.triangles) {
    switch (weights) {
      case Weights::uniform:
        for (int k = 0; k < 3; ++k) {
          add(t[k], t[(k + 1) % 3], 0.5);
          add(t[k], t[(k + 2) % 3], 0.5);
        }
        break;
      case Weights::cotangent: {
        const auto cot = cotangents(c.points[t[0]], c.points[t[1]], c.points[t[2]]);
        for (int k = 0; k < 3; ++k) {
          const int i = t[(k + 1) % 3], j = t[(k + 2) % 3];
          add(i, j, 0.5 * cot[k]);
          add(j, i, 0.5 * cot[k]);
        }
        break;
      }
      case Weights::mean_value:
        for (int k = 0; k < 3; ++k) {
          const int i = t[k], j = t[(k + 1) % 3], l = t[(k + 2) % 3];
          if (i < nb) continue;
          const Vec3 a = c.points[j] - c.points[i], b = c.points[l] - c.points[i];
          const double la = a.norm(), lb = b.norm();
          const double tan_half = std::clamp(tan_half_angle(a, b, la, lb), kMvcTanMin, kMvcTanMax);
          add(i, j, tan_half / std::max(la, edge_floor));
          add(i, l, tan_half / std::max(lb, edge_floor));
        }
        break;
    }
  }
  for (int row = 0; row < ni; ++row) ws.triplets.emplace_back(row, row, ws.diagonal[row]);
  ws.matrix.resize(ni, ni);
  ws.matrix.setFromTriplets(ws.triplets.begin(), ws.triplets.end());
  const std::string size = std::to_string(ni) + "x" + std::to_string(ni);
  if (weights == Weights::mean_value) {
    if (!ws.lu.compute(ws.matrix)) {
      why = "sparse LU factorization of the " + size + " mean-value system failed";
      return false;
    }
    ws.solution = ws.rhs;
    ws.lu.solve(ws.solution);
  } else {
    ws.ldlt.compute(ws.matrix);
    if (ws.ldlt.info() != Eigen::Success) {
      why = "Cholesky factorization of the " + size + " Laplacian failed";
      return false;
    }
    ws.solution = ws.ldlt.solve(ws.rhs);
    if (ws.ldlt.info() != Eigen::Success) {
      why = "Laplacian solve failed";
      return false;
    }
  }
  if (!ws.solution.allFinite()) {
    why = weights == Weights::uniform      ? "non-finite Tutte solution"
          : weights == Weights::mean_value ? "non-finite mean-value solution"
                                           : "non-finite harmonic solution";
    return false;
  }
  for (int i = 0; i < ni; ++i) uv[nb + i] = Vec2(ws.solution(i, 0), ws.solution(i, 1));
  return true;
}

/// Tutte's embedding; the last resort of every method, so a failure throws Error(solver).
void tutte(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv) {
  place_boundary(c, shape, ws, uv);
  std::string why;
  if (!solve_fixed_boundary(c, Weights::uniform, ws, uv, why))
    throw Error(ErrorCode::solver, "region " + std::to_string(c.region) + ": " + why);
}

// ------------------------------------------------------------------------------------------------
// LSCM

/// Least-squares conformal map (Levy et al. 2002). In the isometric frame of a triangle T, the
/// Cauchy-Riemann residual grad v - R90 grad u vanishes exactly when T is mapped by an
/// orientation-preserving similarity, and E = sum_T A_T |grad v - R90 grad u|^2 =
/// sum_T A_T (|grad u|^2 + |grad v|^2) - 2 sum_T (UV area of T). Written so (the symmetric
/// formulation), u and v each get the cotangent Laplacian and the area term couples them only
/// along the chart boundary (the signed area of the UV polygon is
/// 1/2 sum_{boundary edges ij} (u_i v_j - u_j v_i)), which keeps the system as sparse as two
/// Laplacians. A triangle whose doubled area is floored (degenerate) has its Dirichlet terms
/// computed with the floored area A' > A, i.e. scaled by A / A' like its area term must be for
/// the energy to stay a sum of squares: that triangle's area coupling is corrected by
/// (A / A' - 1). Two boundary vertices far apart are pinned; the normal equations (symmetric
/// positive definite on a connected chart) are solved with sparse LDLT, u and v coupled.
bool solve_lscm(const Chart& c, Workspace& ws, std::vector<Vec2>& uv) {
  const int n = c.n(), nb = c.nb;
  // Pins: the boundary vertex farthest from boundary vertex 0, then the one farthest from it.
  int pin0 = 0;
  double best = -1.0;
  for (int i = 0; i < nb; ++i) {
    const double d = (c.points[i] - c.points[0]).sqrnorm();
    if (d > best) best = d, pin0 = i;
  }
  int pin1 = pin0 == 0 ? 1 : 0;
  best = -1.0;
  for (int i = 0; i < nb; ++i) {
    if (i == pin0) continue;
    const double d = (c.points[i] - c.points[pin0]).sqrnorm();
    if (d > best) best = d, pin1 = i;
  }
  double distance = (c.points[pin1] - c.points[pin0]).norm();
  if (!(distance > 0.0) || !std::isfinite(distance)) distance = 1.0;
  uv[pin0] = Vec2(0, 0);
  uv[pin1] = Vec2(distance, 0);

  ws.var.assign(static_cast<std::size_t>(n), -1);
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (i != pin0 && i != pin1) ws.var[i] = m++;
  if (m == 0) return true;
  ws.triplets.clear();
  ws.rhs1.setZero(2 * m);
  // E = X^T Q X over X = (u, v); adds `value` to Q(row (a, qa), column (b, qb)) (callers add the
  // symmetric entry too). Only the lower triangle is stored (all SimplicialLDLT reads); columns
  // of pinned variables go to the right-hand side of Q_ff X_f = -Q_fp X_p.
  auto add = [&](int a, int qa, int b, int qb, double value) {
    const int ra = ws.var[a], rb = ws.var[b];
    if (ra < 0) return;
    const int row = ra + qa * m;
    if (rb < 0)
      ws.rhs1[row] -= value * uv[b][qb];
    else if (row >= rb + qb * m)
      ws.triplets.emplace_back(row, rb + qb * m, value);
  };
  // -coef * (u_i v_j - u_j v_i), i.e. -2 coef x (the UV area term of a counter-clockwise edge ij).
  auto area_coupling = [&](int i, int j, double coef) {
    add(i, 0, j, 1, -0.5 * coef);
    add(j, 1, i, 0, -0.5 * coef);
    add(j, 0, i, 1, 0.5 * coef);
    add(i, 1, j, 0, 0.5 * coef);
  };
  for (const auto& t : c.triangles) {
    const Vec3* p[3] = {&c.points[t[0]], &c.points[t[1]], &c.points[t[2]]};
    double dots[3], longest = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = *p[(k + 1) % 3] - *p[k], b = *p[(k + 2) % 3] - *p[k];
      dots[k] = OpenMesh::dot(a, b);
      longest = std::max(longest, a.sqrnorm());
    }
    const double area2 = OpenMesh::cross(*p[1] - *p[0], *p[2] - *p[0]).norm();
    const double floored = floored_doubled_area(area2, longest);
    for (int k = 0; k < 3; ++k) {
      const double w = 0.5 * dots[k] / floored;  // cot / 2 of corner k, on the opposite edge
      const int i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      for (int q = 0; q < 2; ++q) {
        add(i, q, i, q, w);
        add(j, q, j, q, w);
        add(i, q, j, q, -w);
        add(j, q, i, q, -w);
      }
    }
    const double ratio = area2 / floored;
    if (ratio < 1.0)
      for (int k = 0; k < 3; ++k) area_coupling(t[k], t[(k + 1) % 3], ratio - 1.0);
  }
  for (int i = 0; i < nb; ++i) area_coupling(i, (i + 1) % nb, 1.0);
  ws.matrix.resize(2 * m, 2 * m);
  ws.matrix.setFromTriplets(ws.triplets.begin(), ws.triplets.end());
  ws.ldlt.compute(ws.matrix);
  if (ws.ldlt.info() != Eigen::Success) return false;
  ws.solution1 = ws.ldlt.solve(ws.rhs1);
  if (ws.ldlt.info() != Eigen::Success || !ws.solution1.allFinite()) return false;
  for (int i = 0; i < n; ++i)
    if (ws.var[i] >= 0) uv[i] = Vec2(ws.solution1[ws.var[i]], ws.solution1[m + ws.var[i]]);
  return true;
}

// ------------------------------------------------------------------------------------------------
// ARAP

struct ArapStats {
  std::size_t iterations = 0, halvings = 0, rejected = 0;
};

/// As-rigid-as-possible refinement (Liu et al. 2008) of the bijective start in uv. Energy
/// E = sum_T sum_{edges ij of T} w_ij |(u_j - u_i) - R_T (x_j - x_i)|^2, w_ij = cot / 2 of the
/// opposite angle, x in T's isometric frame. Local step: R_T = the rotation closest to
/// S_T = sum w_ij (u_j - u_i)(x_j - x_i)^T, in 2D angle = atan2(S10 - S01, S00 + S11). Global
/// step: the cotangent Laplacian L u = b(R), vertex 0 pinned, factored once. A global step that
/// makes a positive triangle non-positive is halved toward the previous UVs (the energy of any
/// point between them is not above the previous one's); after kArapMaxHalvings failures the chart
/// keeps its previous UVs and stops. Returns false if the factorization fails or a step is
/// non-finite.
bool run_arap(const Chart& c, const ParameterizeOptions& options, Workspace& ws,
              std::vector<Vec2>& uv, ArapStats& stats) {
  const int n = c.n();
  const std::size_t nf = c.triangles.size();
  ws.frames.resize(nf);
  ws.half_cot.resize(nf);
  ws.rotation.resize(nf);
  ws.positive.resize(nf);
  ws.triplets.clear();
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = c.triangles[f];
    std::array<Vec2, 3>& x = ws.frames[f];
    double area2 = 0.0, longest = 0.0;
    isometric_frame(c.points[t[0]], c.points[t[1]], c.points[t[2]], x, area2, longest);
    const double area = floored_doubled_area(area2, longest);
    for (int k = 0; k < 3; ++k) {
      const double w =
          0.5 * ((x[(k + 1) % 3] - x[k]) | (x[(k + 2) % 3] - x[k])) / area;  // cot(corner k) / 2
      ws.half_cot[f][k] = w;
      const int i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      if (i > 0) ws.triplets.emplace_back(i - 1, i - 1, w);
      if (j > 0) ws.triplets.emplace_back(j - 1, j - 1, w);
      if (i > 0 && j > 0) {
        ws.triplets.emplace_back(i - 1, j - 1, -w);
        ws.triplets.emplace_back(j - 1, i - 1, -w);
      }
    }
  }
  ws.matrix.resize(n - 1, n - 1);
  ws.matrix.setFromTriplets(ws.triplets.begin(), ws.triplets.end());
  ws.ldlt.compute(ws.matrix);
  if (ws.ldlt.info() != Eigen::Success) return false;

  auto area_of = [&](const std::vector<Vec2>& q, std::size_t f) {
    const auto& t = c.triangles[f];
    return signed_area(q[t[0]], q[t[1]], q[t[2]]);
  };
  // Local step: best rotations for uv; returns the energy with them.
  auto local_step = [&]() {
    double energy = 0.0;
    for (std::size_t f = 0; f < nf; ++f) {
      const auto& t = c.triangles[f];
      const std::array<Vec2, 3>& x = ws.frames[f];
      double s00 = 0.0, s01 = 0.0, s10 = 0.0, s11 = 0.0;
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const double w = ws.half_cot[f][k];
        const Vec2 du = uv[t[b]] - uv[t[a]], dx = x[b] - x[a];
        s00 += w * du[0] * dx[0];
        s01 += w * du[0] * dx[1];
        s10 += w * du[1] * dx[0];
        s11 += w * du[1] * dx[1];
      }
      const double angle = std::atan2(s10 - s01, s00 + s11);
      const Vec2 r(std::cos(angle), std::sin(angle));
      ws.rotation[f] = r;
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const Vec2 du = uv[t[b]] - uv[t[a]], dx = x[b] - x[a];
        const Vec2 d = du - Vec2(r[0] * dx[0] - r[1] * dx[1], r[1] * dx[0] + r[0] * dx[1]);
        energy += ws.half_cot[f][k] * d.sqrnorm();
      }
    }
    return energy;
  };
  // Global step: next = argmin E(., rotations), vertex 0 kept.
  auto global_step = [&]() {
    ws.rhs.setZero(n - 1, 2);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto& t = c.triangles[f];
      const std::array<Vec2, 3>& x = ws.frames[f];
      const Vec2 r = ws.rotation[f];
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3, i = t[a], j = t[b];
        const double w = ws.half_cot[f][k];
        const Vec2 dx = x[b] - x[a];
        const Vec2 rdx = w * Vec2(r[0] * dx[0] - r[1] * dx[1], r[1] * dx[0] + r[0] * dx[1]);
        // Row i: w (u_i - u_j) = -w R dx; row j: w (u_j - u_i) = w R dx.
        if (i > 0) {
          ws.rhs(i - 1, 0) -= rdx[0];
          ws.rhs(i - 1, 1) -= rdx[1];
          if (j == 0) {
            ws.rhs(i - 1, 0) += w * uv[0][0];
            ws.rhs(i - 1, 1) += w * uv[0][1];
          }
        }
        if (j > 0) {
          ws.rhs(j - 1, 0) += rdx[0];
          ws.rhs(j - 1, 1) += rdx[1];
          if (i == 0) {
            ws.rhs(j - 1, 0) += w * uv[0][0];
            ws.rhs(j - 1, 1) += w * uv[0][1];
          }
        }
      }
    }
    ws.solution = ws.ldlt.solve(ws.rhs);
    if (ws.ldlt.info() != Eigen::Success || !ws.solution.allFinite()) return false;
    ws.next.resize(static_cast<std::size_t>(n));
    ws.next[0] = uv[0];
    for (int i = 1; i < n; ++i) ws.next[i] = Vec2(ws.solution(i - 1, 0), ws.solution(i - 1, 1));
    return true;
  };

  for (std::size_t f = 0; f < nf; ++f) ws.positive[f] = area_of(uv, f) > 0.0 ? 1 : 0;
  double energy = local_step();
  for (int it = 0; it < options.arap_iterations; ++it) {
    if (!global_step()) return false;
    // Largest step 2^-h toward next that keeps every positive triangle positive.
    bool accepted = false;
    ws.trial.resize(static_cast<std::size_t>(n));
    for (int h = 0; h <= kArapMaxHalvings && !accepted; ++h) {
      if (h > 0) ++stats.halvings;
      const double step = std::ldexp(1.0, -h);
      for (int i = 0; i < n; ++i)
        ws.trial[i] = h == 0 ? ws.next[i] : uv[i] + step * (ws.next[i] - uv[i]);
      accepted = true;
      for (std::size_t f = 0; f < nf && accepted; ++f)
        if (ws.positive[f] && !(area_of(ws.trial, f) > 0.0)) accepted = false;
    }
    if (!accepted) {
      ++stats.rejected;
      break;
    }
    uv.swap(ws.trial);
    for (std::size_t f = 0; f < nf; ++f) ws.positive[f] = area_of(uv, f) > 0.0 ? 1 : 0;
    ++stats.iterations;
    const double previous = energy;
    energy = local_step();
    if (options.arap_tolerance > 0.0 && !(previous - energy > options.arap_tolerance * previous))
      break;
  }
  return true;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Names

const char* to_string(ParamMethod method) {
  switch (method) {
    case ParamMethod::tutte:
      return "tutte";
    case ParamMethod::mvc:
      return "mvc";
    case ParamMethod::harmonic:
      return "harmonic";
    case ParamMethod::lscm:
      return "lscm";
    case ParamMethod::arap:
      return "arap";
  }
  return "unknown";
}

ParamMethod parse_param_method(const std::string& name) {
  for (ParamMethod m : {ParamMethod::tutte, ParamMethod::mvc, ParamMethod::harmonic,
                        ParamMethod::lscm, ParamMethod::arap})
    if (name == to_string(m)) return m;
  throw Error(ErrorCode::invalid_option, "unknown parameterization method '" + name +
                                             "' (expected tutte, mvc, harmonic, lscm or arap)");
}

const char* to_string(BoundaryShape shape) {
  switch (shape) {
    case BoundaryShape::circle:
      return "circle";
    case BoundaryShape::square:
      return "square";
    case BoundaryShape::ellipse:
      return "ellipse";
    case BoundaryShape::rounded:
      return "rounded";
  }
  return "unknown";
}

BoundaryShape parse_boundary_shape(const std::string& name) {
  for (BoundaryShape s : {BoundaryShape::circle, BoundaryShape::square, BoundaryShape::ellipse,
                          BoundaryShape::rounded})
    if (name == to_string(s)) return s;
  throw Error(ErrorCode::invalid_option, "unknown boundary shape '" + name +
                                             "' (expected rounded, ellipse, circle or square)");
}

// ------------------------------------------------------------------------------------------------
// Driver

ParameterizeResult parameterize(Mesh& mesh, const ParameterizeOptions& options) {
  using OpenMesh::FaceHandle;
  using OpenMesh::HalfedgeHandle;
  using OpenMesh::VertexHandle;

  switch (options.method) {
    case ParamMethod::tutte:
    case ParamMethod::mvc:
    case ParamMethod::harmonic:
    case ParamMethod::lscm:
    case ParamMethod::arap:
      break;
    default:
      throw Error(ErrorCode::invalid_option, "unknown parameterization method (value " +
                                                 std::to_string(static_cast<int>(options.method)) +
                                                 ")");
  }
  if (options.boundary != BoundaryShape::circle && options.boundary != BoundaryShape::square &&
      options.boundary != BoundaryShape::ellipse && options.boundary != BoundaryShape::rounded)
    throw Error(ErrorCode::invalid_option, "unknown boundary shape (value " +
                                               std::to_string(static_cast<int>(options.boundary)) +
                                               ")");
  if (options.arap_iterations < 0)
    throw Error(ErrorCode::invalid_option, "arap_iterations must be >= 0 (got " +
                                               std::to_string(options.arap_iterations) + ")");
  if (!(options.arap_tolerance >= 0.0) || !std::isfinite(options.arap_tolerance))
    throw Error(ErrorCode::invalid_option, "arap_tolerance must be finite and >= 0 (got " +
                                               std::to_string(options.arap_tolerance) + ")");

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
  std::vector<VertexHandle> region_vertices, boundary;
  std::vector<HalfedgeHandle> boundary_halfedges;
  std::vector<int> stack;
  std::vector<double> areas;
  std::vector<Vec2> local_uv;
  Chart chart;
  Workspace ws;
  std::string why;

  const std::size_t step_limit = mesh.n_halfedges() + 1;
  auto in_region = [&](HalfedgeHandle h, int r) {
    return !mesh.is_boundary(h) && region[mesh.face_handle(h)] == r;
  };
  auto count_flips = [&](const std::vector<Vec2>& q) {
    std::size_t flips = 0;
    for (const auto& t : chart.triangles)
      if (signed_area(q[t[0]], q[t[1]], q[t[2]]) < 0.0) ++flips;
    return flips;
  };
  auto fall_back_to_tutte = [&](BoundaryShape shape) {
    tutte(chart, shape, ws, local_uv);
    ++result.fallbacks;
    ++result.fallbacks_to_tutte;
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
    chart.boundary_length.clear();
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
          chart.boundary_length.push_back(mesh.calc_edge_length(h));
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

    // 4. The chart in local numbering: boundary 0..nb-1 in loop order, then interior vertices.
    chart.region = r;
    chart.nb = static_cast<int>(boundary.size());
    chart.points.clear();
    for (VertexHandle v : boundary) chart.points.push_back(mesh.point(v));
    for (VertexHandle v : region_vertices) {
      if (v_bstamp[v.idx()] == r) continue;
      v_local[v.idx()] = static_cast<int>(chart.points.size());
      chart.points.push_back(mesh.point(v));
    }
    chart.triangles.resize(static_cast<std::size_t>(nf));
    for (int i = 0; i < nf; ++i) {
      const HalfedgeHandle h0 = mesh.halfedge_handle(FaceHandle(faces[i]));
      const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
      const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
      chart.triangles[i] = {v_local[mesh.to_vertex_handle(h0).idx()],
                            v_local[mesh.to_vertex_handle(h1).idx()],
                            v_local[mesh.to_vertex_handle(h2).idx()]};
    }
    local_uv.assign(chart.points.size(), Vec2(0, 0));

    // 5. The chart's UVs by the requested method; failures fall back (and are counted).
    switch (options.method) {
      case ParamMethod::tutte:
        tutte(chart, options.boundary, ws, local_uv);
        break;
      case ParamMethod::mvc:
        place_boundary(chart, options.boundary, ws, local_uv);
        if (!solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why))
          fall_back_to_tutte(options.boundary);
        break;
      case ParamMethod::harmonic: {
        place_boundary(chart, options.boundary, ws, local_uv);
        if (!solve_fixed_boundary(chart, Weights::cotangent, ws, local_uv, why)) {
          fall_back_to_tutte(options.boundary);
          break;
        }
        const std::size_t flips = count_flips(local_uv);
        if (flips == 0 || !options.harmonic_fallback) break;
        result.harmonic_flips_replaced += flips;
        if (solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why)) {
          ++result.fallbacks;
          ++result.fallbacks_to_mvc;
        } else {
          fall_back_to_tutte(options.boundary);
        }
        break;
      }
      case ParamMethod::lscm:
        if (!solve_lscm(chart, ws, local_uv)) fall_back_to_tutte(BoundaryShape::circle);
        break;
      case ParamMethod::arap: {
        // Bijective start: mean value on the circle (Tutte if that fails), scaled to the chart's
        // 3D area so that the rigid energy compares like with like.
        // The ellipse start when a fitted boundary is asked for (closer to the chart's shape;
        // from the rounded start, whose corners ARAP's free boundary does not keep, it ends
        // with higher angle distortion), else the circle: never the square (its collapsed
        // triangles could not unfold without a flip).
        const BoundaryShape start =
            options.boundary == BoundaryShape::ellipse || options.boundary == BoundaryShape::rounded
                ? BoundaryShape::ellipse
                : BoundaryShape::circle;
        place_boundary(chart, start, ws, local_uv);
        if (!solve_fixed_boundary(chart, Weights::mean_value, ws, local_uv, why))
          tutte(chart, start, ws, local_uv);
        double area3 = 0.0, area_uv = 0.0;
        for (const auto& t : chart.triangles) {
          area3 += 0.5 * OpenMesh::cross(chart.points[t[1]] - chart.points[t[0]],
                                         chart.points[t[2]] - chart.points[t[0]])
                             .norm();
          area_uv += signed_area(local_uv[t[0]], local_uv[t[1]], local_uv[t[2]]);
        }
        const double scale = std::sqrt(area3 / area_uv);
        if (area3 > 0.0 && area_uv > 0.0 && std::isfinite(scale))
          for (Vec2& q : local_uv) q *= scale;
        ArapStats stats;
        const bool ok = run_arap(chart, options, ws, local_uv, stats);
        result.arap_iterations += stats.iterations;
        result.arap_step_halvings += stats.halvings;
        result.arap_rejected_steps += stats.rejected;
        if (!ok) fall_back_to_tutte(BoundaryShape::circle);
        break;
      }
    }

    // 6. Write the corners, classify the triangles.
    areas.resize(static_cast<std::size_t>(nf));
    double chart_area = 0.0;
    for (int i = 0; i < nf; ++i) {
      const HalfedgeHandle h0 = mesh.halfedge_handle(FaceHandle(faces[i]));
      const HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
      const HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
      const std::array<int, 3>& t = chart.triangles[i];
      const Vec2 a = local_uv[t[0]], b = local_uv[t[1]], c = local_uv[t[2]];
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

ParameterizeResult parameterize_tutte(Mesh& mesh, const ParameterizeOptions& options) {
  ParameterizeOptions tutte_options = options;
  tutte_options.method = ParamMethod::tutte;
  return parameterize(mesh, tutte_options);
}

}  // namespace diskify
