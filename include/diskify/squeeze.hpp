#pragma once
/// \file squeeze.hpp
/// Splitting charts that a fixed-boundary map squeezes. Tutte, mean-value and harmonic maps
/// shrink a long protrusion of a chart (a finger whose only boundary is at its root)
/// exponentially with its length over its girth, so its triangles get almost no texture. Such
/// a chart is split by a farthest-point Voronoi partition of its faces (then refined so every
/// piece is a disk) and the mesh is parameterized again, for a few rounds.

#include <cstddef>
#include <cstdint>

#include "diskify/mesh.hpp"
#include "diskify/parameterize.hpp"

namespace diskify {

struct SqueezeOptions {
  /// A triangle is squeezed when its share of the chart's UV area is below `ratio` times its
  /// share of the chart's 3D area (1e-4: shrunk 100 times in length relative to the chart).
  double ratio = 1e-8;
  /// A chart is split when its squeezed triangles hold more than this fraction of its 3D area.
  double fraction = 0.001;
  int max_rounds = 4;      ///< split / re-parameterize rounds at most (>= 0; 0 = only measure)
  int samples = 2;         ///< Voronoi samples per split chart (>= 2)
  std::uint64_t seed = 0;  ///< seeds the splits
};

struct SqueezeResult {
  std::size_t squeezed_charts = 0;  ///< charts found squeezed in the first round
  std::size_t rounds = 0;           ///< rounds that split something (each re-parameterizes)
  std::size_t splits = 0;           ///< charts split over all rounds
  std::size_t charts = 0;           ///< charts at the end
  std::size_t remaining = 0;        ///< charts still squeezed at the end (max_rounds reached)
  /// The last parameterization, when rounds > 0 (its counts describe the final UVs).
  ParameterizeResult parameterization;
};

/// For a mesh whose regions (face_region, ids 0..k-1, every region a disk) were parameterized
/// with `param`: finds squeezed charts (see SqueezeOptions), splits each by a Voronoi partition
/// of its faces with options.samples farthest-point samples on the geodesic dual graph, refines
/// the pieces to disks (Algorithm 1), renumbers the regions 0..k'-1 in order of their lowest
/// face and parameterizes the whole mesh again with `param`; repeats while charts are squeezed,
/// up to options.max_rounds. Charts with zero 3D or UV area are never counted as squeezed.
/// Deterministic for a given seed. Throws Error(invalid_option) for options out of range.
SqueezeResult split_squeezed_charts(Mesh& mesh, const ParameterizeOptions& param,
                                    const SqueezeOptions& options = {});

}  // namespace diskify
