#pragma once
/// \file zero_area.hpp
/// The last guarantee of every pipeline: no UV triangle of (numerically) zero area on a triangle
/// that has 3D area. Fixed-boundary maps (tutte, mvc, harmonic) squeeze long protrusions
/// exponentially, conformal ones (lscm) too, and arap and slim start from such a map; the squeeze
/// rounds (squeeze.hpp, split_charts.hpp) fix most charts in a few rounds, and this pass splits
/// what is left until nothing is.
///
/// Definition. In a chart with total 3D area A3 and total UV area Auv (sums of |area|), a
/// triangle "has 3D area" when its 3D area is above kZeroAreaRel x A3, and its UV triangle has
/// "zero area" when |UV area| <= kZeroAreaRel x Auv (the threshold of
/// ParameterizeResult::degenerate_triangles). Relative to its own chart, so the packing's uniform
/// scale does not change the verdict.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "diskify/mesh.hpp"
#include "diskify/parameterize.hpp"

namespace diskify {

/// The relative epsilon of the definition above (= the degenerate-triangle threshold).
inline constexpr double kZeroAreaRel = 1e-14;

struct ZeroAreaResult {
  std::size_t found = 0;      ///< zero-area UV triangles (with 3D area) before the pass
  std::size_t charts = 0;     ///< charts that held them, before the pass
  std::size_t rounds = 0;     ///< split / unwrap-again rounds run
  std::size_t isolated = 0;   ///< triangles made charts of their own (the last round)
  std::size_t remaining = 0;  ///< zero-area UV triangles after the pass (0 unless Tutte fails)
  ParameterizeResult parameterization;  ///< totals over the unwraps the rounds made
};

/// Faces of face_region(mesh) (ids 0..k-1) whose UV triangle in halfedge_uv has zero area while
/// their 3D triangle has area (see the definition above), ascending.
std::vector<int> zero_area_faces(Mesh& mesh);

/// For a mesh whose regions are disks unwrapped with `param`: while some chart has zero-area UV
/// triangles (zero_area_faces), splits it and unwraps the new charts again with `param`. In
/// rounds 1..max_rounds each edge-connected group of zero-area triangles becomes a chart (it
/// gets a map of its own, at its own scale) and the rest of the chart another; pieces that are
/// not disks are split into disks (Algorithm 1). In the last round every zero-area triangle
/// left becomes a chart of its own (a single triangle's map has its full area), so the pass
/// always ends with none. New charts whose map overlaps itself are unwrapped again without
/// overlap (unwrap_without_overlap). Region ids are renumbered 0..k'-1 (refine_to_disks's
/// order) when anything is split. Deterministic for a given seed.
ZeroAreaResult split_zero_area(Mesh& mesh, const ParameterizeOptions& param, std::uint64_t seed,
                               int max_rounds = 3);

}  // namespace diskify
