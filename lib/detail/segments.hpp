#pragma once
// Shared by overlap.cpp and the slim optimizer: do two edges of a chart's boundary cross?

#include <vector>

#include "diskify/mesh.hpp"

namespace diskify::detail {

struct Segment {
  Vec2 a, b;
  int va, vb;  ///< vertex ids of the ends (segments that share one are adjacent: not tested)
  int face;    ///< the face the segment belongs to (reported to callers)
};

/// Index of the first segment of the first pair of non-adjacent segments that touch, or -1.
/// "Touch" is conservative: closed segments whose orientation tests rounding could decide count
/// as touching. Expected O(n): a uniform grid of about one cell per segment over their bounding
/// box, pairs tested per cell. cell_start and cell_items are scratch.
int first_touching_segment(const std::vector<Segment>& segs, std::vector<int>& cell_start,
                           std::vector<int>& cell_items);

}  // namespace diskify::detail
