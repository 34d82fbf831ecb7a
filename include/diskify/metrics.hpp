#pragma once
/// \file metrics.hpp
/// Benchmark metrics (Shay et al., "A dataset and benchmark for mesh parameterization"; the
/// definitions are in shared/reference/metrics.md) on any mesh with UVs, ours or another
/// program's, given as a UvMesh (read one with read_uv_obj).
///
/// Preprocessing (metrics.md): per-face 3D areas a3 and absolute UV areas auv are each
/// normalized to sum 1, i.e. the 3D mesh is scaled by sqrt(1 / A3_total) and the UVs by
/// sqrt(1 / Auv_total). Every triangle of the UvMesh is a face (polygons arrive as their fan
/// triangles). The Jacobian J of a face maps the face's own 2D frame (first axis along corner 0
/// -> corner 1, second axis so that corner 2 has a positive coordinate) to UV, after both
/// normalizations; sigma1 >= sigma2 >= 0 are its singular values. A face is *flipped* when
/// det J < 0, i.e. when its UV triangle winds clockwise.
///
/// Degenerate faces: a face with zero 3D area (a3 = 0) has no Jacobian. It still counts in the
/// two discrepancy sums (with weight a3 = 0 in the angle sum, and with its auv in the area sum),
/// but it is skipped by everything built on ratios or the Jacobian: flipped fraction (numerator
/// and denominator), max area distortion, max angle distortion, symmetric Dirichlet; their count
/// is Metrics::degenerate_faces. No value is clamped: a face with a3 > 0 and a zero UV area (or a
/// UV triangle collapsed to a segment, sigma2 = 0) makes max area distortion, max angle
/// distortion and symmetric Dirichlet +inf, as their definitions say; the discrepancies are
/// bounded (area <= 2, angle <= 6 pi) and never infinite.

#include <cstddef>
#include <string>

#include "diskify/io.hpp"

namespace diskify {

/// The benchmark's cut length: 1/2 * sum of the 3D lengths of the UV boundary edges (UV edges
/// with one triangle) that are not boundary edges of the 3D mesh (3D edges with one triangle),
/// with the 3D mesh scaled to unit total area. 0 for a mesh without area.
double benchmark_cut_length(const UvMesh& mesh);

/// Number of charts: connected components of triangles sharing a UV edge (both UV corners).
/// Triangles with a repeated (or missing, -1) UV index are not counted, such as Diskify's output
/// triangles without a mesh face (a fan triangle with a repeated corner, a face repair skipped),
/// which sit on the vts of a chart; a zero-area UV triangle with three distinct vts is.
std::size_t count_charts(const UvMesh& mesh);

/// Why an evaluation failed, in the order the checks run (metrics.md's failures, then ours).
enum class EvalFailure {
  none,
  missing_output,  ///< the UV mesh file does not exist (evaluate_obj)
  no_faces,        ///< the UV mesh has no triangle
  missing_uvs,     ///< a face corner has no texture coordinate (uv index -1)
  non_finite_uv,   ///< some `vt` value is NaN or infinite
  zero_uv_area,    ///< total UV area (sum of |auv| before normalization) < 1e-8
  zero_mesh_area   ///< total 3D area is 0, so nothing can be normalized (not in metrics.md: an
                   ///< input without area, never seen in the benchmark's data)
};

/// "none", "missing output", "no faces", "missing UVs", "non-finite UV", "zero UV area",
/// "zero 3D area".
const char* to_string(EvalFailure failure);

struct EvaluateOptions {
  /// Pixels along the longer side of the UV bounding box for the overlap raster (square pixels,
  /// so the shorter side gets proportionally fewer); 1 .. 16384, 0 = do not compute the overlap
  /// (Metrics::overlap stays NaN). Memory: one byte per pixel.
  int overlap_resolution = 1024;
};

/// One mesh's scores. Metric fields are NaN when `failed` (and overlap when it was not asked
/// for); counts are 0 when failed unless noted.
struct Metrics {
  bool failed = false;
  EvalFailure failure = EvalFailure::none;
  std::string failure_reason;  ///< one line with the detail (which vt, which face), "" if none

  /// v/f not preserved (metrics.md's "Remeshed"): a different vertex count, a vertex moved by
  /// more than 1e-5 in some coordinate, or a different list of fan triangles (count, order or
  /// corner order) than the input's. Computed whenever the UV mesh exists, failed or not.
  bool remeshed = false;
  std::string remeshed_reason;  ///< the first difference found, "" if not remeshed

  // Sizes of the UV mesh (always filled when it exists).
  std::size_t vertices = 0;   ///< `v` count
  std::size_t uvs = 0;        ///< `vt` count
  std::size_t triangles = 0;  ///< faces after fan triangulation

  // Charts: components of triangles sharing a UV edge (count_charts), each tested as a disk on
  // the UV mesh itself (its vertices are the vt indices): every UV edge in at most two triangles,
  // every vertex's triangles one fan, V - E + F = 1 and exactly one boundary loop.
  std::size_t charts = 0;
  std::size_t disk_charts = 0;

  std::size_t degenerate_faces = 0;  ///< a3 = 0: skipped by the ratio and Jacobian metrics
  std::size_t zero_uv_faces = 0;     ///< a3 > 0 but auv = 0: these make the maxima +inf
  std::size_t flipped_faces = 0;     ///< det J < 0, among the faces with a3 > 0

  double area_discrepancy = 0.0;      ///< sum_f |auv_f - a3_f|
  double angle_discrepancy = 0.0;     ///< sum_f a3_f sum_corners |theta3D - thetaUV|
  double flipped = 0.0;               ///< p = flipped_faces / (triangles - degenerate), min(p, 1-p)
  double max_area_distortion = 0.0;   ///< max_f (auv/a3 + a3/auv) - 2
  double max_angle_distortion = 0.0;  ///< max_f (sigma1/sigma2 + sigma2/sigma1) - 2
  double symmetric_dirichlet = 0.0;   ///< sum_f 1/2 a3_f (s1^2 + s2^2 + s1^-2 + s2^-2)
  double cut_length = 0.0;            ///< benchmark_cut_length
  /// Rasterized UV overlap: the fraction of covered pixels that two or more UV triangles cover
  /// (0 = no overlap, 1 = everything covered twice); see evaluate() for the raster.
  double overlap = 0.0;
  double utilization = 0.0;       ///< sum_f |UV area| / area of [0,1]^2 (unnormalized UVs)
  double bbox_utilization = 0.0;  ///< sum_f |UV area| / area of the UV bounding box
};

/// Scores `uv_mesh` (the output) against `input` (the mesh it was made from). Every metric is
/// computed on the UV mesh's own `v`/`f`, as the benchmark does; `input` only decides
/// `remeshed`. Failures (metrics.md: no faces, a corner without UVs, any non-finite `vt`, total
/// UV area < 1e-8; ours: no 3D area) are results, not errors. Angles come from the side lengths
/// by the law of cosines with the cosine clamped to [-1, 1]; a face whose 3D or UV triangle has
/// a side of length exactly zero counts 2 pi for each of its three corners (as the benchmark's
/// code does).
///
/// Overlap raster: the bounding box of the UVs the triangles use is covered by square pixels,
/// overlap_resolution of them along its longer side. UVs are snapped to 1/65536 of a pixel and
/// every triangle (either winding) covers the pixels whose centers lie inside it, with an exact
/// integer edge test and a tie rule for centers on an edge (the edge owns them iff it points up,
/// or left when horizontal), so two triangles sharing an edge or a vertex never both cover a
/// pixel; triangles that snap to zero area cover nothing. overlap = pixels covered at least twice
/// / pixels covered at least once.
///
/// Throws diskify::Error(invalid_input) for an inconsistent UvMesh (a vertex or uv index out of
/// range, triangles and uv_triangles of different sizes) and Error(invalid_option) for an
/// overlap_resolution outside 0 .. 16384.
Metrics evaluate(const Soup& input, const UvMesh& uv_mesh, const EvaluateOptions& options = {});

/// evaluate() on the OBJ at `uv_obj_path` (read_uv_obj); a path that does not exist is the
/// benchmark's "missing output" failure. Read errors of an existing file throw diskify::Error.
Metrics evaluate_obj(const Soup& input, const std::string& uv_obj_path,
                     const EvaluateOptions& options = {});

/// One line: "FAILED (reason)" or the scores, e.g. "charts 2 (2 disks) area 0.5 angle 0 flipped
/// 0% max-area 0.5 max-angle 0 sym-dirichlet 2.333 cut 1.414 overlap 0% utilization 50% (bbox
/// 100%) v/f preserved", with the remeshed reason when v/f were not preserved.
std::string summary_line(const Metrics& metrics);

}  // namespace diskify
