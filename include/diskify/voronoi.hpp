#pragma once
/// \file voronoi.hpp
/// Farthest-point sampling jointly with the Voronoi partition of the dual graph (paper section
/// 4.1, the incremental scheme of Maggioni et al. [38]), on the whole mesh or on a face set.

#include <cstdint>
#include <vector>

#include "diskify/dual_graph.hpp"

namespace diskify {

/// Deterministic 64-bit generator (splitmix64). Its output is specified here, not by a standard
/// library distribution, so a seed gives the same samples on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform integer in [0, n) by rejection (no modulo bias), n > 0.
  std::uint64_t below(std::uint64_t n);

 private:
  std::uint64_t state_;
};

struct VoronoiResult {
  int cells = 0;                ///< number of samples = number of cells (all non-empty)
  std::vector<int> samples;     ///< sample face per cell
  std::size_t relaxations = 0;  ///< distance updates performed (cost measure)
};

/// Reusable FPS-Voronoi engine. Scratch arrays are sized |F| once; each call touches only the
/// faces of its set, so the recursion in refine costs O(|set| log |set|) per call.
class FpsVoronoi {
 public:
  explicit FpsVoronoi(const DualGraph& dual);

  /// Partitions the face set `faces` into `samples` Voronoi cells of farthest-point samples
  /// (the first sample is drawn from `seed`; each next one is the face farthest from all
  /// previous ones, ties to the lowest face index). Faces unreachable from every sample (other
  /// components) are infinitely far, so each component gets a sample before any extra one, and
  /// sampling goes on past `samples` until every face is reached. With |faces| <= samples every
  /// face becomes its own cell. Writes the cell (0..cells-1) of faces[i] into cell_of[i].
  /// If `first_face` is one of `faces`, it is the first sample instead of a random one.
  VoronoiResult partition(const std::vector<int>& faces, int samples, std::uint64_t seed,
                          std::vector<int>& cell_of, int first_face = -1);

 private:
  const DualGraph& dual_;
  std::vector<double> dist_;
  std::vector<int> cell_;
  std::vector<std::uint32_t> mark_;
  std::uint32_t epoch_ = 0;
};

}  // namespace diskify
