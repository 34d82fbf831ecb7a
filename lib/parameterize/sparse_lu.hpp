#pragma once
/// \file sparse_lu.hpp
/// Private to lib/parameterize/: the LU factorization of mean-value systems (symmetric pattern,
/// unsymmetric values), with its factor storage.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include "chart.hpp"

namespace diskify::param {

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
  /// Gives the memory back.
  void release() {
    std::free(data_);
    data_ = nullptr;
    capacity_ = 0;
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
  /// Factors a (square, symmetric pattern); false if a pivot is zero or not finite.
  bool compute(const SparseMatrix& a);
  /// Overwrites b with A^-1 b, column by column.
  void solve(UvMatrix& b);
  /// Frees the factors and the scratch (compute must run again before solve).
  void release();

 private:
  int n_ = 0;
  std::vector<int> old_of_new_, new_of_old_, parent_, flag_, count_, start_, pattern_;
  std::vector<int> c_start_, c_fill_, c_index_, r_start_, r_fill_, r_index_;
  std::vector<double> c_value_, r_value_, d_, yz_, w_;
  LargeArray<int> row_;
  LargeArray<double> lu_;
};
}  // namespace diskify::param
