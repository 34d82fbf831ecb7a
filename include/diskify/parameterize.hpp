#pragma once
/// \file parameterize.hpp
/// Per-chart UV parameterization of disk regions (paper section 4.3): Tutte, mean-value
/// coordinates, harmonic (cotangent), LSCM and ARAP.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

enum class ParamMethod {
  tutte,     ///< uniform weights, fixed convex boundary: bijective
  mvc,       ///< Floater's mean-value weights, fixed convex boundary: bijective
  harmonic,  ///< cotangent weights, fixed boundary: can flip on obtuse meshes
  lscm,      ///< least-squares conformal maps, free boundary, two pinned vertices: can flip
  arap,      ///< as-rigid-as-possible (local/global) from an MVC start; steps never add flips
  slim       ///< symmetric Dirichlet minimization (SLIM), free boundary, from an MVC start; no
             ///< step ever flips a triangle
};

enum class BoundaryShape {
  circle,   ///< unit circle by arc length (strictly convex: no collapsed triangles)
  square,   ///< perimeter of [0,1]^2 by arc length; triangles with all corners on one side collapse
  ellipse,  ///< an ellipse with the chart's length-to-width ratio (edge-path length between the
            ///< two boundary vertices farthest apart, over twice the largest distance from that
            ///< path; clamped to [1, 8]), its two ends on the major axis and each boundary arc
            ///< between them on one half by arc length. Strictly convex: no collapsed triangles.
  rounded   ///< the default: a rounded rectangle, the curve x^4 + y^4 + 0.1 (x^2 + y^2) = 1.1
            ///< stretched to the chart's length-to-width ratio and placed as the ellipse is. Its
            ///< curvature stays positive (strictly convex: no collapsed triangles) and it fills
            ///< 91.8% of its bounding rectangle (the ellipse 78.5%), so charts pack tighter:
            ///< measured on the shared meshes against the ellipse, higher packing utilization
            ///< for slightly higher distortion (BENCHMARKS.md)
};

/// "tutte", "mvc", "harmonic", "lscm", "arap", "slim".
const char* to_string(ParamMethod method);
/// Inverse of to_string(ParamMethod); throws diskify::Error(invalid_option) naming the value.
ParamMethod parse_param_method(const std::string& name);
/// "circle", "square", "ellipse", "rounded".
const char* to_string(BoundaryShape shape);
/// Inverse of to_string(BoundaryShape); throws diskify::Error(invalid_option) naming the value.
BoundaryShape parse_boundary_shape(const std::string& name);

/// SLIM's quadratic proxy (parameterize.cpp's slim).
enum class SlimProxy {
  isotropic,  ///< the default: one reweighted Laplacian for u and v (n x n, the mean of SLIM's two
              ///< weights per triangle); about 8x cheaper to factor, and measured on the shared
              ///< meshes with lower mean area and angle discrepancy at the same iteration cap
              ///< (BENCHMARKS.md, "The isotropic proxy")
  full        ///< SLIM's 2n x 2n proxy with the anisotropic weight matrix W_T of each triangle
};

/// "isotropic", "full".
const char* to_string(SlimProxy proxy);
/// Inverse of to_string(SlimProxy); throws diskify::Error(invalid_option) naming the value.
SlimProxy parse_slim_proxy(const std::string& name);

/// How slim solves its isotropic proxy (the full proxy is always factored).
enum class SlimSolver {
  automatic,  ///< the default: amg for charts of at least slim_amg_min_vertices vertices, else
              ///< direct
  direct,     ///< a sparse LDL^T factorization per iteration (Eigen's SimplicialLDLT)
  amg         ///< conjugate gradients preconditioned by smoothed-aggregation multigrid
};

/// "auto", "direct", "amg".
const char* to_string(SlimSolver solver);
/// Inverse of to_string(SlimSolver); throws diskify::Error(invalid_option) naming the value.
SlimSolver parse_slim_solver(const std::string& name);

struct ParameterizeOptions {
  ParamMethod method = ParamMethod::tutte;          ///< per-chart method
  BoundaryShape boundary = BoundaryShape::rounded;  ///< fixed boundary of tutte, mvc, harmonic
                                                    ///< (lscm and arap have free boundaries)
  int arap_iterations = 10;       ///< maximum local/global iterations per chart (>= 0)
  double arap_tolerance = 0.0;    ///< stop once the relative ARAP energy decrease of an iteration
                                  ///< is below this (>= 0); 0 = always run arap_iterations
  bool harmonic_fallback = true;  ///< harmonic: redo a chart that has flipped triangles with mvc
  int slim_iterations = 10;       ///< slim: maximum iterations per chart (>= 0)
  double slim_tolerance = 1e-3;   ///< slim: stop once an iteration lowers the energy by less than
                                  ///< this fraction of it (>= 0)
  int slim_refresh = 1;           ///< slim: refactor SLIM's proxy every this many iterations (>= 1)
  int slim_memory = 0;            ///< slim: L-BFGS pairs that correct a stale proxy (>= 0)
  SlimProxy slim_proxy = SlimProxy::isotropic;     ///< slim: the quadratic proxy
  SlimSolver slim_solver = SlimSolver::automatic;  ///< slim: how the isotropic proxy is solved
  /// slim with the isotropic proxy: a chart still this distorted after its iterations (its
  /// energy per unit 3D area minus 4, at the map's own scale; >= 0, +inf: never) and under
  /// slim_amg_min_vertices vertices
  /// goes on, for up to slim_iterations more, with SLIM's full proxy. The isotropic proxy's one
  /// weight per triangle stalls on squeezed maps, whose Jacobians stretch one way thousands of
  /// times more than the other (cow: charts left at distortion 6e4 after 10 iterations, 41
  /// with the full proxy; BENCHMARKS.md, "The full proxy for squeezed maps"). A chart stopped
  /// by slim_give_up does not go on.
  double slim_full_proxy_from = 100.0;
  /// slim with amg: conjugate gradients stop at this residual relative to the right-hand side.
  double slim_cg_tolerance = 1e-4;
  /// slim with SlimSolver::automatic: charts of at least this many vertices solve the proxy
  /// with amg (>= 0) ...
  int slim_amg_min_vertices = 20000;
  /// ... and from this many their mean-value start (>= 0): below it the sparse LU is faster
  /// (turbineblade's starts of up to 75k vertices: 1.8 s by LU, 2.3 s by amg; kitten level 1's
  /// of up to 200k: 4.6 s with LU from 80k, 3.7 s with amg from 20k).
  int slim_amg_start_min_vertices = 80000;
  /// slim: reject every line-search step that would make the chart's boundary fold at a vertex
  /// or cross itself, so the map stays a bijection (its start is one). Costs distortion where
  /// the unguarded optimum overlaps; split_charts and the cut pipeline use it only for charts
  /// whose unguarded map overlaps (overlap.hpp), and cut_to_cones for its trials. Guarded
  /// charts also minimize a boundary barrier (Smith & Schaefer 2015) that keeps boundary parts
  /// apart, and a start whose boundary points coincide (a slit's two sides) is moved apart first.
  bool slim_guard = false;
  /// slim: start from the chart's current UVs (halfedge_uv, e.g. an earlier map of the same
  /// faces before a slit) when every one of its triangles has positive UV area, instead of the
  /// mean-value map; a chart with a flipped or collapsed triangle gets the usual start.
  bool warm_start = false;
  /// slim: a chart of at least slim_give_up_min_vertices vertices stops optimizing once its
  /// energy cannot come down to this distortion (energy per unit 3D area minus 4, the measure of
  /// split_charts.hpp): from its third iteration on, the energy extrapolated geometrically from
  /// the last two decreases is still above it. Its region is listed in
  /// ParameterizeResult::slim_given_up. For charts that will be split anyway (split_charts sets
  /// it); +inf, the default: never. Small charts are exempt: their energy falls too unevenly
  /// to extrapolate (on the shared meshes a 13-vertex chart went from 1.2 to 0.007).
  double slim_give_up = std::numeric_limits<double>::infinity();
  int slim_give_up_min_vertices = 2000;
  /// Threads that unwrap charts at once (OpenMP): 0 = the machine's cores. Every chart's map is
  /// computed on one thread from its own inputs only, so the result is byte-identical for every
  /// thread count.
  int threads = 0;
};

struct ParameterizeResult {
  std::size_t charts = 0;
  std::size_t flipped_triangles = 0;     ///< UV triangles with negative signed area
  std::size_t degenerate_triangles = 0;  ///< UV triangles with |signed area| <= 1e-14 * chart area
  /// Charts whose requested method was replaced: harmonic charts with flips redone with mvc
  /// (harmonic_fallback), and charts redone with Tutte because a solve failed or gave
  /// non-finite values. fallbacks == fallbacks_to_mvc + fallbacks_to_tutte.
  std::size_t fallbacks = 0;
  std::size_t fallbacks_to_mvc = 0;    ///< harmonic charts with flips, redone with mvc
  std::size_t fallbacks_to_tutte = 0;  ///< failed solves (or a failed mvc redo), redone with Tutte
  std::size_t harmonic_flips_replaced = 0;  ///< flipped triangles of the harmonic maps replaced
  std::size_t arap_iterations = 0;          ///< local/global iterations run, over all charts
  /// Times an ARAP global step was halved because it made a positive triangle non-positive.
  std::size_t arap_step_halvings = 0;
  std::size_t arap_rejected_steps = 0;  ///< ARAP steps abandoned after 10 halvings (chart stops)
  std::size_t slim_iterations = 0;      ///< SLIM iterations run, over all charts
  std::size_t slim_halvings = 0;        ///< SLIM line-search halvings, over all charts
  std::size_t slim_factorizations = 0;  ///< SLIM proxy factorizations, over all charts
  std::size_t slim_amg_charts = 0;      ///< SLIM charts whose proxy was solved by amg
  std::size_t slim_cg_iterations = 0;   ///< conjugate-gradient iterations of those solves
  std::size_t slim_amg_fallbacks = 0;   ///< amg charts finished with the direct factorization
  std::size_t slim_guarded = 0;         ///< SLIM charts optimized again with overlap-free steps
  /// SLIM charts the isotropic proxy left squeezed (ParameterizeOptions::slim_full_proxy_from),
  /// continued with the full proxy.
  std::size_t slim_full_proxy = 0;
  std::size_t slim_skipped = 0;  ///< charts whose start had a non-positive triangle (not optimized)
  /// SLIM: symmetric Dirichlet energy per unit 3D area (>= 4, 4 = isometric), area-weighted mean
  /// over the charts, of the scaled start and of the result.
  double slim_energy_start = 0.0, slim_energy_end = 0.0;
  double optimize_seconds = 0.0;  ///< wall seconds spent optimizing (slim), within parameterize()
  /// Regions whose optimization stopped early (ParameterizeOptions::slim_give_up), increasing;
  /// this call's only (accumulate() leaves it as it is).
  std::vector<int> slim_given_up;
};

/// Recounts result.flipped_triangles and result.degenerate_triangles over every chart's current
/// UVs (halfedge_uv), as parameterize() counts them.
void count_uv_triangles(Mesh& mesh, ParameterizeResult& result);

/// Adds the counts of `more` (a later parameterize_regions call) to `total`: charts, flipped and
/// degenerate triangles, fallbacks, iterations, seconds; the energies are left as they are.
void accumulate(ParameterizeResult& total, const ParameterizeResult& more);

/// Parameterizes every region of face_region(mesh) on its own with options.method and writes
/// chart-local UVs into halfedge_uv(mesh) for every corner (all corners of a vertex inside one
/// chart get the same UV). Every region must be a disk (one boundary loop); otherwise throws
/// diskify::Error(topology). Throws Error(invalid_option) for arap_iterations < 0 or a negative
/// or non-finite arap_tolerance. Never writes NaN or infinite coordinates.
///
/// Chart scale: tutte, mvc and harmonic charts lie in the unit disk (circle), in [-1, 1]^2
/// (ellipse and rounded: their long half-axis is 1) or in [0,1]^2 (square); lscm and arap charts
/// are in the mesh's units (lscm pins two boundary vertices at their 3D distance; arap starts from
/// the mvc map scaled to the chart's 3D area).
///
/// Per method (boundary vertices by arc length, as parameterize_tutte):
/// - tutte: uniform Laplacian, sparse Cholesky. Square boundary: the corners are the boundary
///   vertices closest to the arc-length quarters; triangles with all corners on one side get
///   zero area and are counted as degenerate.
/// - mvc: w_ij = (tan(a/2) + tan(b/2)) / |x_i - x_j| (Floater 2003), sparse LU. Degenerate
///   input: edge lengths are floored at 1e-12 x the chart's mean edge length and tan(a/2) is
///   clamped to [1e-12, 1e12], so every weight is positive and finite.
/// - harmonic: w_ij = (cot g + cot d) / 2; cotangents use the triangle's doubled area floored
///   at 1e-12 x its longest edge squared (a zero-area triangle gets finite, huge weights on its
///   short side). Weights can be negative: flips are counted, and with harmonic_fallback a chart
///   with flips is redone with mvc.
/// - lscm: conformal energy (Levy et al. 2002) in each triangle's isometric 2D frame, normal
///   equations with sparse LDLT; pins the boundary vertex farthest from the first boundary
///   vertex at (0, 0) and the one farthest from it at (d, 0). Triangle areas are floored as for
///   harmonic. Flips are counted, not repaired.
/// - arap: local/global (Liu et al. 2008) from the mvc map with the ellipse boundary when
///   options.boundary is ellipse or rounded (from the rounded one it ends with higher angle
///   distortion), else the circle (never the square), cotangent Laplacian factored once per
///   chart (one vertex pinned); a global step that makes a
///   positive triangle non-positive is halved toward the previous UVs (up to 10 times, else the
///   chart stops at its previous UVs), so arap adds no flips to its bijective start.
/// Any failed solve or non-finite result redoes the chart with Tutte (circle for lscm and arap,
/// else options.boundary) and is counted in fallbacks. If Tutte itself fails (non-finite input
/// coordinates) throws diskify::Error(solver).
ParameterizeResult parameterize(Mesh& mesh, const ParameterizeOptions& options = {});

/// parameterize() on the listed regions only (ids of face_region(mesh), each at most once): the
/// corners of every other region keep their UVs, and the counts describe the listed charts
/// (charts = regions.size()). For loops that split a few charts and unwrap only those again.
/// Throws Error(invalid_option) for an id outside 0..k-1.
ParameterizeResult parameterize_regions(Mesh& mesh, const ParameterizeOptions& options,
                                        const std::vector<int>& regions);

/// Tutte's embedding (uniform weights) of every region of face_region(mesh): the region's
/// boundary loop goes onto the unit circle by arc length (zero-length boundary edges get a
/// small floor so boundary points stay distinct), interior vertices solve the uniform
/// Laplace equation (Eigen sparse Cholesky). Writes chart-local UVs (inside the unit disk)
/// into halfedge_uv(mesh) for every corner. Every region must be a disk (one boundary loop);
/// otherwise throws diskify::Error(topology). Never writes NaN.
/// Same as parameterize() with method tutte (options.method is ignored; options.boundary is
/// used).
ParameterizeResult parameterize_tutte(Mesh& mesh, const ParameterizeOptions& options = {});

}  // namespace diskify
