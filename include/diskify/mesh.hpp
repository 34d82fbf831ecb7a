#pragma once
/// \file mesh.hpp
/// The mesh type and the named properties ("labels") that the stages share. Each label has one
/// accessor; its name string exists only here.

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Utils/PropertyManager.hh>

namespace diskify {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};

/// Manifold, consistently oriented triangle mesh with double-precision points.
using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using Vec2 = OpenMesh::Vec2d;
using Vec3 = OpenMesh::Vec3d;

/// Region (chart) id per face; -1 = unassigned.
inline OpenMesh::FProp<int> face_region(Mesh& mesh) {
  return OpenMesh::getOrMakeProperty<OpenMesh::FaceHandle, int>(mesh, "f:region");
}
/// Index of the input vertex each mesh vertex comes from (repair and cut duplicate vertices).
inline OpenMesh::VProp<int> vertex_origin(Mesh& mesh) {
  return OpenMesh::getOrMakeProperty<OpenMesh::VertexHandle, int>(mesh, "v:origin");
}
/// Index of the input face (polygon) each mesh triangle comes from.
inline OpenMesh::FProp<int> face_origin(Mesh& mesh) {
  return OpenMesh::getOrMakeProperty<OpenMesh::FaceHandle, int>(mesh, "f:origin");
}
/// Texture coordinate per corner: the UV of to_vertex(h) inside face(h).
inline OpenMesh::HProp<Vec2> halfedge_uv(Mesh& mesh) {
  return OpenMesh::getOrMakeProperty<OpenMesh::HalfedgeHandle, Vec2>(mesh, "h:uv");
}
/// Cut flag per edge (set by the cut stage).
inline OpenMesh::EProp<bool> edge_cut(Mesh& mesh) {
  return OpenMesh::getOrMakeProperty<OpenMesh::EdgeHandle, bool>(mesh, "e:cut");
}

}  // namespace diskify
