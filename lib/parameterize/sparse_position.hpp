#pragma once
/// \file sparse_position.hpp
/// Private to lib/parameterize/: where a stored entry of a compressed column-major matrix lives
/// in its value array (slim.cpp's assembly, amg.cpp's full-from-lower copy).

#include <Eigen/SparseCore>
#include <algorithm>

namespace diskify::param {

/// The value position of the stored entry (row, col) of a compressed column-major matrix with
/// sorted inner indices.
inline int value_position(const Eigen::SparseMatrix<double>& m, int row, int col) {
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  return static_cast<int>(std::lower_bound(inner + outer[col], inner + outer[col + 1], row) -
                          inner);
}

}  // namespace diskify::param
