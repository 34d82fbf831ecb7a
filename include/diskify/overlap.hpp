#pragma once
/// \file overlap.hpp
/// Is each chart's map injective? A map of a disk that is locally injective (every UV triangle
/// positive, the UV angles around every interior vertex summing to 2 pi and around every
/// boundary vertex to less than 2 pi) and whose boundary curve does not cross itself is a
/// bijection onto the region the boundary encloses (a classical result, see e.g. Lipman 2014,
/// "Bijective mappings of meshes with boundary and the degree in mesh processing", or Weber &
/// Zorin 2014). So a chart overlaps itself iff one of these checks fails; the test is
/// conservative: a boundary that touches itself (up to rounding) counts as crossing.

#include <string>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

enum class OverlapKind {
  flip,      ///< a UV triangle with negative signed area
  fold,      ///< UV angles around a vertex sum past 2 pi (a branch point or a folded boundary)
  boundary,  ///< two boundary edges of the chart cross or touch (not at their shared vertex)
};

/// "flip", "fold" or "boundary".
const char* to_string(OverlapKind kind);

struct ChartOverlap {
  int region = -1;  ///< the chart (face_region id)
  OverlapKind kind = OverlapKind::boundary;
  int face = -1;  ///< a face of the chart at the overlap (where a split should start)
};

/// The charts of face_region(mesh) (ids 0..k-1) whose UVs (halfedge_uv) overlap themselves, in
/// increasing region order, one entry per overlapping chart (its first failed check, in the
/// order flip, fold, boundary). `regions`, if given, restricts the test to those ids. Cost:
/// O(F) for the triangles and angles, and expected O(B) for the boundary edges B (a uniform
/// grid over each chart's boundary; pairs in a cell are tested with orientation predicates
/// whose rounding error is bounded, so that near-touching counts as touching).
std::vector<ChartOverlap> find_chart_overlaps(Mesh& mesh,
                                              const std::vector<int>* regions = nullptr);

}  // namespace diskify
