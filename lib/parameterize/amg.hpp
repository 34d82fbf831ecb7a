#pragma once
/// \file amg.hpp
/// Private to lib/parameterize/: conjugate gradients preconditioned by smoothed-aggregation
/// algebraic multigrid (Vanek, Mandel, Brezina 1996, "Algebraic multigrid by smoothed
/// aggregation for second and fourth order elliptic problems"), for the SPD Laplacian-like
/// systems of large charts, where a sparse Cholesky factorization costs O(n^1.5).
///
/// Setup, O(nnz) per level: greedy aggregation of the strongly connected unknowns, a piecewise
/// constant tentative prolongator (the Laplacian's near null space is the constants), smoothed
/// once by damped Jacobi; coarse matrices are the Galerkin products P^T A P, down to a few
/// hundred unknowns factored directly. A V(1,1)-cycle with symmetric Gauss-Seidel (forward
/// before, backward after the coarse correction) is a symmetric positive definite
/// preconditioner, so conjugate gradients apply.
///
/// update() keeps the aggregates and prolongators and recomputes only the Galerkin products
/// from new values of the same pattern (slim's reweighted proxy from iteration to iteration).
/// With set_threads(), the passes over large levels (matrix-vector products, the Galerkin
/// products' columns, the Krylov vectors' updates and dot products) run on OpenMP threads; each
/// output entry is computed by one thread in a fixed order, and the dot products are summed per
/// fixed block of rows, so the same input gives the same bits for any number of threads. The
/// Gauss-Seidel smoother stays serial.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

namespace diskify::param {

class AmgSolver {
 public:
  using Matrix = Eigen::SparseMatrix<double>;
  /// Two right-hand sides (or solutions) side by side, row i = unknown i: slim's (u, v), whose
  /// interleaved 2n-vectors map onto it without a copy.
  using Block = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

  /// The hierarchy for the SPD matrix whose lower triangle is `lower` (the pattern of
  /// every later update()). False if the coarsest factorization fails.
  bool setup(const Matrix& lower);
  /// New values, same pattern as setup's: recomputes the coarse matrices, keeps the
  /// prolongators. False if the coarsest factorization fails.
  bool update(const Matrix& lower);
  /// Solves A x = b for both columns by preconditioned CG from x = 0 (one CG per column, sharing
  /// every pass over the matrices), until |r| <= tolerance |b| in each column or
  /// max_iterations. Returns the iterations run (max_iterations + 1 if not converged).
  int solve(const Block& b, Block& x, double tolerance, int max_iterations);

  /// Solves a x = b for a nonsymmetric a (full, column-major, with a_t its transpose) whose
  /// symmetric part was given to setup(), by BiCGSTAB (van der Vorst 1992) right-preconditioned
  /// with the cycle, one per column, from x = 0. Same return as solve(); also
  /// max_iterations + 1 on a breakdown.
  int solve_nonsymmetric(const Matrix& a_t, const Block& b, Block& x, double tolerance,
                         int max_iterations);

  /// Threads for the passes over large levels (>= 1; 1: serial). Does not change any result.
  void set_threads(int threads) { threads_ = threads > 1 ? threads : 1; }

  int levels() const { return static_cast<int>(levels_.size()); }
  /// Whether the hierarchy reached a small coarsest level (kCoarsest unknowns or a few times
  /// that). Strongly varying coefficients can stall the aggregation, leaving a large coarsest
  /// matrix whose factorization would cost what multigrid is meant to save: callers factor the
  /// whole system instead.
  bool coarse_enough() const;
  /// Unknowns of level l (0 = the finest).
  int size(int l) const { return static_cast<int>(levels_[l].a.rows()); }

 private:
  struct Level {
    Matrix a;     ///< full symmetric matrix of the level (column i = row i)
    Matrix p, r;  ///< prolongator from the next coarser level, and its transpose (both
                  ///< column-major: restriction gathers P's columns, prolongation R's)
    Eigen::VectorXd inverse_diagonal;
    Block x, b, residual;  ///< cycle buffers (x and b: levels below the finest)
  };

  bool finish_hierarchy();
  /// One V-cycle from level l down, on b into x.
  void cycle(int l, const Block& b, Block& x);
  void copy_lower(const Matrix& lower);

  std::vector<Level> levels_;
  std::vector<int> full_source_;  ///< per entry of levels_[0].a: its entry in the lower triangle
  std::vector<std::vector<double>> accumulators_;  ///< the sparse products' columns, per thread
  int threads_ = 1;
  std::vector<int> marker_, rows_;  ///< scratch of the sparse products' patterns
  std::vector<Matrix> ap_;          ///< A_l P_l per level, its pattern fixed at setup
  Eigen::SimplicialLDLT<Matrix> coarsest_;
  /// One V-cycle on r into z.
  void precondition(const Block& r, Block& z);

  Block r_, z_, p_, q_, r0_, s_, t_, zs_;
  std::vector<double> partial_;  ///< the dot products' sums per block of rows
};

}  // namespace diskify::param
