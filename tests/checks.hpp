#pragma once
// Independent checks for the tests: they recount topology with code that shares nothing with
// the library's topology module.

#include <doctest/doctest.h>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/mesh.hpp"
#include "diskify/repair.hpp"

namespace checks {

/// Corners (face halfedges) whose UVs differ, bit for bit, between two copies of one mesh (the
/// same halfedges; checked).
inline std::size_t differing_uvs(diskify::Mesh& a, diskify::Mesh& b) {
  REQUIRE(a.n_halfedges() == b.n_halfedges());
  auto ua = diskify::halfedge_uv(a);
  auto ub = diskify::halfedge_uv(b);
  std::size_t n = 0;
  for (auto h : a.halfedges())
    if (!a.is_boundary(h) && !(ua[h][0] == ub[h][0] && ua[h][1] == ub[h][1])) ++n;
  return n;
}

/// The soup's triangles as a mesh, face i = soup face i (reversed if `flip`), without repair:
/// every soup face must be a triangle that OpenMesh accepts.
inline diskify::Mesh build_mesh(const diskify::Soup& soup, bool flip = false) {
  diskify::Mesh mesh;
  std::vector<OpenMesh::VertexHandle> vh;
  for (const diskify::Vec3& p : soup.points) vh.push_back(mesh.add_vertex(p));
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    REQUIRE(soup.degree(f) == 3);
    const int* v = soup.face(f);
    const OpenMesh::FaceHandle fh = flip ? mesh.add_face(vh[v[2]], vh[v[1]], vh[v[0]])
                                         : mesh.add_face(vh[v[0]], vh[v[1]], vh[v[2]]);
    REQUIRE(fh.is_valid());
  }
  return mesh;
}

inline diskify::Vec3 centroid(const diskify::Mesh& mesh, OpenMesh::FaceHandle f) {
  diskify::Vec3 c(0, 0, 0);
  for (OpenMesh::VertexHandle v : mesh.fv_range(f)) c += mesh.point(v);
  return c / 3.0;
}

/// face_region(mesh)[f] = rule(face index, face centroid).
inline void set_regions(diskify::Mesh& mesh,
                        const std::function<int(int, const diskify::Vec3&)>& rule) {
  auto region = diskify::face_region(mesh);
  for (OpenMesh::FaceHandle f : mesh.faces()) region[f] = rule(f.idx(), centroid(mesh, f));
}

/// One more than the largest region id (0 for a mesh without faces).
inline int region_count(diskify::Mesh& mesh) {
  auto region = diskify::face_region(mesh);
  int k = 0;
  for (OpenMesh::FaceHandle f : mesh.faces()) k = std::max(k, region[f] + 1);
  return k;
}

/// Calls f() and checks that it throws diskify::Error with `code` and a message containing
/// `fragment`.
template <class F>
void expect_error(F&& f, diskify::ErrorCode code, const std::string& fragment) {
  bool thrown = false;
  try {
    f();
  } catch (const diskify::Error& e) {
    thrown = true;
    INFO("message: " << e.what());
    CHECK(e.code() == code);
    CHECK(std::string(e.what()).find(fragment) != std::string::npos);
  }
  CHECK(thrown);
}

/// The meshes of the shared folder named by $DISKIFY_SHARED_MESHES: the second column of its
/// MANIFEST.tsv, as full paths, in manifest order. Empty when the variable is unset (the sweeps
/// then skip themselves); a set variable whose manifest cannot be read fails the test.
inline std::vector<std::string> shared_mesh_files() {
  const char* folder = std::getenv("DISKIFY_SHARED_MESHES");
  if (!folder || !*folder) return {};
  std::ifstream manifest(std::string(folder) + "/MANIFEST.tsv");
  REQUIRE_MESSAGE(manifest.good(), "cannot open " << folder << "/MANIFEST.tsv");
  std::vector<std::string> files;
  std::string line;
  std::getline(manifest, line);  // header
  while (std::getline(manifest, line)) {
    std::istringstream s(line);
    std::string collection, file;
    std::getline(s, collection, '\t');
    std::getline(s, file, '\t');
    if (!file.empty()) files.push_back(std::string(folder) + "/" + file);
  }
  return files;
}

using SimpleMesh = OpenMesh::TriMesh_ArrayKernelT<>;

/// Is the face set a topological disk? Rebuilds it as a standalone OpenMesh mesh (one vertex per
/// distinct input vertex), then requires: every face added (no complex vertex or edge), every
/// vertex manifold, one edge-connected component, exactly one boundary loop, V - E + F = 1.
template <class MeshT>
bool is_disk(const MeshT& mesh, const std::vector<int>& faces) {
  if (faces.empty()) return false;
  SimpleMesh sub;
  std::map<int, SimpleMesh::VertexHandle> vmap;
  for (int f : faces) {
    std::vector<SimpleMesh::VertexHandle> vh;
    for (auto v : mesh.fv_range(typename MeshT::FaceHandle(f))) {
      auto it = vmap.find(v.idx());
      if (it == vmap.end()) {
        const auto p = mesh.point(v);
        it = vmap.emplace(v.idx(),
                          sub.add_vertex(SimpleMesh::Point(float(p[0]), float(p[1]), float(p[2]))))
                 .first;
      }
      vh.push_back(it->second);
    }
    if (!sub.add_face(vh).is_valid()) return false;
  }
  for (auto v : sub.vertices())
    if (!sub.is_manifold(v)) return false;
  // one component
  std::vector<bool> seen(sub.n_faces(), false);
  std::vector<SimpleMesh::FaceHandle> stack{SimpleMesh::FaceHandle(0)};
  seen[0] = true;
  std::size_t reached = 0;
  while (!stack.empty()) {
    auto f = stack.back();
    stack.pop_back();
    ++reached;
    for (auto g : sub.ff_range(f))
      if (!seen[g.idx()]) seen[g.idx()] = true, stack.push_back(g);
  }
  if (reached != sub.n_faces()) return false;
  // boundary loops via OpenMesh's own boundary halfedges
  std::set<int> visited;
  int loops = 0;
  for (auto h : sub.halfedges()) {
    if (!sub.is_boundary(h) || visited.count(h.idx())) continue;
    ++loops;
    auto g = h;
    do {
      visited.insert(g.idx());
      g = sub.next_halfedge_handle(g);
    } while (g != h);
  }
  const long chi = long(sub.n_vertices()) - long(sub.n_edges()) + long(sub.n_faces());
  return loops == 1 && chi == 1;
}

/// Labels of face_region(mesh) as a vector.
inline std::vector<int> labels(diskify::Mesh& mesh) {
  auto region = diskify::face_region(mesh);
  std::vector<int> out(mesh.n_faces());
  for (auto f : mesh.faces()) out[f.idx()] = region[f];
  return out;
}

/// Independent recount: total 3D length of the interior edges between two labels.
inline double boundary_length(const diskify::Mesh& mesh, const std::vector<int>& labels) {
  double length = 0.0;
  for (auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    auto h = mesh.halfedge_handle(e, 0);
    if (labels[std::size_t(mesh.face_handle(h).idx())] !=
        labels[std::size_t(mesh.opposite_face_handle(h).idx())])
      length +=
          (mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h))).norm();
  }
  return length;
}

/// Every face has a label in [0, k) for the k the labels span, every label is used, and every
/// region is a disk by the independent check. Returns k, or -1 on any failure.
inline int check_disk_partition(const diskify::Mesh& mesh, const std::vector<int>& labels) {
  int k = 0;
  for (int l : labels) {
    if (l < 0) return -1;
    k = std::max(k, l + 1);
  }
  std::vector<std::vector<int>> members(static_cast<std::size_t>(k));
  for (std::size_t f = 0; f < labels.size(); ++f) members[labels[f]].push_back(int(f));
  for (auto& m : members)
    if (!is_disk(mesh, m)) return -1;
  return k;
}

}  // namespace checks
