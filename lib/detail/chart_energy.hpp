#pragma once
/// \file chart_energy.hpp
/// Private: the scale-invariant symmetric Dirichlet energy of a chart's map, face by face, as
/// split_charts (the distortion bound) and cone_cuts (the branches of diskify-cut) measure it.
/// For a face with 3D area A, Jacobian J (UV over 3D) and a uniform scale s of the whole chart,
/// the symmetric Dirichlet energy is s^2 |J|^2 + |J^-1|^2 / s^2 >= 4 (4 for an isometry). Over
/// the chart, E(s) = s^2 a + b / s^2 with a = sum A |J|^2 and b = sum A |J^-1|^2, least at
/// s^2 = sqrt(b / a) with value 2 sqrt(a b); the chart's distortion is that per unit area minus
/// 4, so 0 for a map that is an isometry up to scale.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify::detail {

/// Faces whose 3D area is below this fraction of the chart's mean face area carry no energy
/// (their Jacobian is meaningless) and never seed a split or a branch.
inline constexpr double kTinyFace = 1e-8;

/// Per face: 3D area, signed UV area and |J|^2 (UV over 3D), from the first fundamental forms of
/// the two triangles (no frame needed): |J|^2 = tr(M3^-1 Muv). |J^-1|^2 = |J|^2 / det(J)^2.
struct FaceTerms {
  double area3 = 0.0, area_uv = 0.0, frob = 0.0;
};

inline FaceTerms face_terms(Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, OpenMesh::FaceHandle f) {
  const OpenMesh::HalfedgeHandle h0 = mesh.halfedge_handle(f);
  const OpenMesh::HalfedgeHandle h1 = mesh.next_halfedge_handle(h0);
  const OpenMesh::HalfedgeHandle h2 = mesh.next_halfedge_handle(h1);
  const Vec3 p0 = mesh.point(mesh.to_vertex_handle(h0));
  const Vec3 e1 = mesh.point(mesh.to_vertex_handle(h1)) - p0;
  const Vec3 e2 = mesh.point(mesh.to_vertex_handle(h2)) - p0;
  const Vec2 f1 = uv[h1] - uv[h0], f2 = uv[h2] - uv[h0];
  FaceTerms t;
  t.area3 = 0.5 * OpenMesh::cross(e1, e2).norm();
  t.area_uv = 0.5 * (f1[0] * f2[1] - f1[1] * f2[0]);
  const double num = e2.sqrnorm() * f1.sqrnorm() - 2.0 * OpenMesh::dot(e1, e2) * (f1 | f2) +
                     e1.sqrnorm() * f2.sqrnorm();
  t.frob = t.area3 > 0.0 ? num / (4.0 * t.area3 * t.area3) : 0.0;
  return t;
}

/// The sums over a chart's faces (terms[i] of faces[i]) that its distortion needs.
struct ChartEnergy {
  double area3 = 0.0, area_uv = 0.0;
  double a = 0.0, b = 0.0;  ///< sum A |J|^2, sum A |J^-1|^2 (faces with 3D area)
  double tiny = 0.0;        ///< faces with area3 <= tiny carry no energy
  bool collapsed = false;   ///< a face with 3D area has UV area <= 0
  /// s^2 of the best uniform scale.
  double scale2() const { return a > 0.0 && b > 0.0 ? std::sqrt(b / a) : 1.0; }
  /// The chart's distortion: +inf when collapsed, 0 for an empty or isometric chart.
  double distortion() const {
    if (collapsed) return std::numeric_limits<double>::infinity();
    if (!(area3 > 0.0) || !(a > 0.0) || !(b > 0.0)) return 0.0;
    return std::max(0.0, 2.0 * std::sqrt(a * b) / area3 - 4.0);
  }
  /// A face's energy excess over 4 at the chart's best scale (>= 0 up to rounding; +inf if its
  /// UV area is <= 0; 0 for a face without 3D area).
  double excess(const FaceTerms& t) const {
    if (!(t.area3 > tiny)) return 0.0;
    if (!(t.area_uv > 0.0)) return std::numeric_limits<double>::infinity();
    const double s2 = scale2(), det = t.area_uv / t.area3;
    return s2 * t.frob + t.frob / (s2 * det * det) - 4.0;
  }
};

/// Fills terms (one per face of `faces`) and sums them.
inline ChartEnergy chart_energy(Mesh& mesh, const OpenMesh::HProp<Vec2>& uv, const int* faces,
                                int nf, std::vector<FaceTerms>& terms) {
  ChartEnergy m;
  terms.resize(static_cast<std::size_t>(nf));
  for (int i = 0; i < nf; ++i) {
    terms[i] = face_terms(mesh, uv, OpenMesh::FaceHandle(faces[i]));
    m.area3 += terms[i].area3;
    m.area_uv += std::abs(terms[i].area_uv);
  }
  m.tiny = nf > 0 ? kTinyFace * m.area3 / nf : 0.0;
  for (int i = 0; i < nf; ++i) {
    const FaceTerms& t = terms[i];
    if (!(t.area3 > m.tiny)) continue;
    if (!(t.area_uv > 0.0)) {
      m.collapsed = true;
      continue;
    }
    const double det = t.area_uv / t.area3;
    m.a += t.area3 * t.frob;
    m.b += t.area3 * t.frob / (det * det);
  }
  return m;
}

}  // namespace diskify::detail
