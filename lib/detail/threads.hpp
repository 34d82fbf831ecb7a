#pragma once
/// \file threads.hpp
/// Private: how many OpenMP threads a loop over independent tasks gets.

#include <algorithm>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace diskify::detail {

/// The machine's cores (1 without OpenMP).
inline int available_threads() {
#ifdef _OPENMP
  return std::max(1, omp_get_num_procs());
#else
  return 1;
#endif
}

/// Threads for `tasks` independent tasks: `requested` (0 = the machine's cores), at most one per
/// task, at least 1.
inline int thread_count(int requested, int tasks) {
  const int n = requested > 0 ? requested : available_threads();
  return std::max(1, std::min(n, tasks));
}

}  // namespace diskify::detail
