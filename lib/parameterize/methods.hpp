#pragma once
/// \file methods.hpp
/// Private to lib/parameterize/: the buffers every method reuses from chart to chart, and the
/// per-chart methods, one file each (boundary.cpp, fixed_boundary.cpp, lscm.cpp, arap.cpp),
/// that parameterize.cpp (the driver) dispatches to. Every method reads a Chart and writes one
/// UV per local vertex.

#include <Eigen/SparseCholesky>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "amg.hpp"
#include "chart.hpp"
#include "diskify/parameterize.hpp"
#include "sparse_lu.hpp"

namespace diskify::param {

/// SLIM's buffers (slim.cpp).
struct SlimWorkspace {
  std::vector<double> area;                   ///< 3D area per triangle (0: no energy)
  std::vector<std::array<double, 3>> gx, gy;  ///< gradient operator per triangle
  Triplets pattern;                           ///< the proxy's pattern, zero-valued
  SparseMatrix system;                        ///< 2n x 2n proxy, lower triangle
  std::vector<std::array<int, 18>> tri_pos;   ///< per triangle and corner pair p >= q: value
                                              ///< positions of (2p, 2q), (2p or 2p+1, 2q+1)
  std::vector<int> diagonal_pos;              ///< value position of each diagonal entry (of the
                                              ///< proxy in use)
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  SparseMatrix isotropic;                         ///< n x n isotropic proxy, lower triangle
  std::vector<std::array<int, 9>> isotropic_pos;  ///< per triangle and corner pair (k, l): value
                                                  ///< position of (t[k], t[l]), -1 if t[k] < t[l]
  Eigen::VectorXd half_in, half_out, solved;      ///< one coordinate of a solve; a solved 2n-vector
  Eigen::VectorXd x, g, d, trial;                 ///< point, gradient, direction, trial point
  std::vector<Eigen::VectorXd> history_s, history_y;  ///< L-BFGS pairs (ring buffer)
  std::vector<double> history_rho;
  AmgSolver::Block block_out;  ///< amg's solution, (u, v) per row
  /// Per-face values of a chunk of the passes run on threads (Problem::per_face).
  std::vector<std::array<double, 4>> face_values;
  int threads = 1;  ///< threads of the per-face passes (Workspace::set_threads)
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
  AmgSolver amg;  ///< large charts: slim's proxy and the mean-value start (amg.hpp)
  SparseMatrix transposed, lower;
  AmgSolver::Block block_rhs, block_solution;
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
  SlimWorkspace slim;

  /// Threads for the passes inside one chart (the multigrid solver's and slim's per-face ones;
  /// a chart unwrapped alone), 1 inside the chart loop's team. No result depends on it.
  void set_threads(int threads) {
    amg.set_threads(threads);
    slim.threads = threads > 1 ? threads : 1;
  }
};

// boundary.cpp

/// Arc length of every boundary vertex from vertex 0 (arc[nb] = total): boundary edges shorter
/// than kBoundaryEdgeFloor x the mean are lengthened to it; a loop of length 0 gets unit edges.
void boundary_arcs(const Chart& c, std::vector<double>& arc);

/// Writes uv[0..nb) for the boundary loop with `shape` (see BoundaryShape), by arc length.
void place_boundary(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv);

// fixed_boundary.cpp

enum class Weights { uniform, mean_value, cotangent };

/// Frees the triplets, matrices and factors a fixed-boundary solve left in `ws` if it built at
/// least `min_triplets` triplets: an optimization that starts from its map then does not hold
/// both at once (kitten level 1 in diskify-cut: 85 MB of triplets of a 425k-triangle start
/// were still held at the optimization's peak). Small charts keep them, to reuse their memory.
void release_fixed_boundary(Workspace& ws, std::size_t min_triplets);

/// solve_fixed_boundary's amg_min_unknowns that never uses amg.
inline constexpr int kNoAmg = 0x7fffffff;

/// Interior vertices solve sum_j w_ij (u_i - u_j) = 0 with uv[0..nb) fixed. Returns false (with
/// a reason) if a factorization or solve fails or gives non-finite values. Mean-value systems of
/// at least `amg_min_unknowns` interior vertices are solved iteratively (amg.hpp) to a residual
/// of kStartTolerance, and directly if that fails or leaves a triangle that is not positive.
bool solve_fixed_boundary(const Chart& c, Weights weights, Workspace& ws, std::vector<Vec2>& uv,
                          std::string& why, int amg_min_unknowns = kNoAmg);

/// Tutte's embedding on `shape`; the last resort of every method, so a failure throws
/// Error(solver).
void tutte(const Chart& c, BoundaryShape shape, Workspace& ws, std::vector<Vec2>& uv);

// lscm.cpp

/// Least-squares conformal map with two pinned boundary vertices; false if the solve fails.
bool solve_lscm(const Chart& c, Workspace& ws, std::vector<Vec2>& uv);

// arap.cpp

struct ArapStats {
  std::size_t iterations = 0, halvings = 0, rejected = 0;
};

/// ARAP local/global refinement of the bijective start in uv, flip-safe; false if a solve fails.
bool run_arap(const Chart& c, const ParameterizeOptions& options, Workspace& ws,
              std::vector<Vec2>& uv, ArapStats& stats);

// slim.cpp

struct SlimStats {
  std::size_t iterations = 0, halvings = 0, factorizations = 0;
  std::size_t skipped = 0;        ///< charts whose start had a non-positive triangle (kept as is)
  std::size_t guarded = 0;        ///< charts optimized again with overlap-free steps
  std::size_t amg_charts = 0;     ///< charts whose proxy amg solved
  std::size_t cg_iterations = 0;  ///< their conjugate-gradient iterations
  std::size_t amg_fallbacks = 0;  ///< amg charts finished by the direct factorization
  std::size_t given_up = 0;       ///< charts stopped by ParameterizeOptions::slim_give_up
  std::size_t full_proxy = 0;     ///< charts the isotropic proxy left squeezed, continued
  double energy_start = 0.0;      ///< energy of the scaled starts, summed over optimized charts
  double energy_end = 0.0;        ///< the same at the end
  double area = 0.0;              ///< 3D area of the optimized charts

  SlimStats& operator+=(const SlimStats& o) {
    iterations += o.iterations;
    halvings += o.halvings;
    factorizations += o.factorizations;
    skipped += o.skipped;
    guarded += o.guarded;
    amg_charts += o.amg_charts;
    cg_iterations += o.cg_iterations;
    amg_fallbacks += o.amg_fallbacks;
    given_up += o.given_up;
    full_proxy += o.full_proxy;
    energy_start += o.energy_start;
    energy_end += o.energy_end;
    area += o.area;
    return *this;
  }
};

/// Symmetric Dirichlet minimization (SLIM) from the bijective start in uv (scaled to the chart's
/// 3D area first); never makes a triangle non-positive. False if a factorization fails.
bool run_slim(const Chart& c, const ParameterizeOptions& options, Workspace& ws,
              std::vector<Vec2>& uv, SlimStats& stats);

}  // namespace diskify::param
