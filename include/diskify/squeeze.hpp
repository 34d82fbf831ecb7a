#pragma once
/// \file squeeze.hpp
/// Splitting charts that a fixed-boundary map squeezes. Tutte, mean-value and harmonic maps
/// shrink a long protrusion of a chart (a finger whose only boundary is at its root)
/// exponentially with its length over its girth, so its triangles get almost no texture. Such
/// a chart is cut in two along a line that starts at its boundary next to the squeezed part and
/// runs through it, lengthwise through a protrusion; the mesh is then parameterized again, for
/// a few rounds.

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
  int samples = 2;         ///< Voronoi samples of the fallback split (>= 2)
  std::uint64_t seed = 0;  ///< seeds the splits
};

struct SqueezeResult {
  std::size_t squeezed_charts = 0;  ///< charts found squeezed in the first round
  std::size_t rounds = 0;           ///< rounds that split something (each re-parameterizes)
  std::size_t splits = 0;           ///< charts split over all rounds
  std::size_t charts = 0;           ///< charts at the end
  std::size_t remaining = 0;        ///< charts still squeezed at the end (max_rounds reached)
  std::size_t slit_edges = 0;       ///< slit_squeezed_disks: edges cut open
  /// The last parameterization, when rounds > 0 (its counts describe the final UVs).
  ParameterizeResult parameterization;
};

/// For a mesh whose regions (face_region, ids 0..k-1, every region a disk) were parameterized
/// with `param`: finds squeezed charts (see SqueezeOptions) and splits each in two. Its boundary
/// loop is cut into two arcs of equal length at the boundary point nearest (geodesic dual graph)
/// to its most squeezed face and at the opposite point, and each face goes to the arc it is
/// nearer to: both sides are connected and reach the boundary, so they are disks unless they
/// touch at a vertex, and the line between them runs from the boundary into the squeezed part.
/// (If that leaves a side empty, a Voronoi partition with options.samples farthest-point
/// samples is used instead.) The pieces are refined to disks (Algorithm 1), the regions
/// renumbered 0..k'-1 in order of their lowest face, and the whole mesh parameterized again with
/// `param`; repeats while charts are squeezed, up to options.max_rounds. Charts with zero 3D or
/// UV area are never counted as squeezed. Deterministic for a given seed. Throws
/// Error(invalid_option) for options out of range.
SqueezeResult split_squeezed_charts(Mesh& mesh, const ParameterizeOptions& param,
                                    const SqueezeOptions& options = {});

/// The same for a mesh cut to one disk per component (cut_to_disk: face_region holds the
/// component), where splitting would break "one disk per component": each edge-connected group
/// of squeezed triangles gets a slit instead, the shortest edge path from an interior corner of
/// its most squeezed triangle to the disk's boundary, cut open with cut_mesh (a path from the
/// boundary keeps a disk a disk: validated). Then the mesh is parameterized again; repeats
/// while disks are squeezed, up to options.max_rounds. `splits` counts the slits and
/// `slit_edges` their edges; vertices along a slit get copies as with any cut.
SqueezeResult slit_squeezed_disks(Mesh& mesh, const ParameterizeOptions& param,
                                  const SqueezeOptions& options = {});

}  // namespace diskify
