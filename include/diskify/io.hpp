#pragma once
/// \file io.hpp
/// Reading any OBJ / OFF / PLY (ascii or binary) / STL file into a raw polygon soup that records
/// exactly what the file says (no vertex duplication, no dropped or re-split faces), and writing
/// Diskify's results. Every format goes through an exact parser of our own, because OpenMesh 9's
/// readers change those files silently or, on hostile input, exhaust memory (see the comments at
/// the top of lib/io/read.cpp and of each format's file, lib/io/obj.cpp, off.cpp, ply.cpp and
/// stl.cpp, for what was measured).

#include <array>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "diskify/mesh.hpp"

namespace diskify {

/// The file as written: vertices in file order, faces (polygons) in file order.
struct Soup {
  std::vector<Vec3> points;  ///< one per `v` line / vertex element
  std::vector<int> face_offsets{
      0};  ///< face f uses face_indices[face_offsets[f] .. face_offsets[f+1])
  std::vector<int> face_indices;  ///< 0-based vertex indices, validated to be in range

  std::size_t n_vertices() const { return points.size(); }
  std::size_t n_faces() const { return face_offsets.size() - 1; }
  int degree(std::size_t f) const { return face_offsets[f + 1] - face_offsets[f]; }
  const int* face(std::size_t f) const { return face_indices.data() + face_offsets[f]; }
  void add_face(const std::vector<int>& indices) {
    face_indices.insert(face_indices.end(), indices.begin(), indices.end());
    face_offsets.push_back(static_cast<int>(face_indices.size()));
  }
};

/// Reads `path` (format from the extension: .obj .off .ply .stl, case-insensitive).
/// Throws diskify::Error naming the file and the cause when the file is missing, unreadable,
/// truncated, has no faces, non-finite coordinates or out-of-range indices.
Soup read_soup(const std::string& path);

/// Reads a mesh held in memory exactly as read_soup reads a file with those bytes: `format` is
/// "obj", "off", "ply" or "stl" (case-insensitive, a leading '.' allowed), `name` stands for
/// the path in error messages. Throws diskify::Error(invalid_option) for another format.
Soup read_soup_from_memory(const std::string& data, const std::string& format,
                           const std::string& name = "<memory>");

/// Writes `path` atomically: `write` fills a stream opened on a temporary file next to `path`,
/// which is renamed over `path` only when `write` returns and the stream is good. On any
/// failure the temporary is removed and diskify::Error is thrown; no partial file remains.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// What Diskify's OBJ holds: the input's vertices, one UV per distinct (mesh vertex, UV) pair, and
/// the output triangles (input faces in input order, polygons as fan triangles) with their
/// input vertex and UV indices. Metrics and writers share it; read_uv_obj reads any OBJ into it.
struct UvMesh {
  std::vector<Vec3> points;                      ///< the input's vertices
  std::vector<Vec2> uvs;                         ///< `vt` values, in order of first use
  std::vector<std::array<int, 3>> triangles;     ///< input vertex indices, fan order
  std::vector<std::array<int, 3>> uv_triangles;  ///< indices into uvs, same corners; -1 = a
                                                 ///< corner without a `vt` (read_uv_obj only)
  std::vector<int> region;  ///< face_region per triangle, -1 if skipped or unknown (read)
};

/// Reads any OBJ with texture coordinates (Diskify's or another program's) through the same
/// parser as read_soup: `v` and `vt` in file order (uvs keeps the file's `vt` numbering; `vt u`
/// without v reads v = 0), faces in file order, polygons as their fan triangles (v0, vi, vi+1)
/// with the matching `vt` corners; negative (relative) `v` and `vt` indices are resolved. A face
/// corner without a `vt` index ("f 1 2 3", "f 1//1 ...") gets uv index -1; non-finite `vt`
/// values are kept (metrics reports both as failures). Faces with fewer than 3 corners give no
/// triangle; a file without faces gives an empty UvMesh. region is -1 everywhere. Throws
/// diskify::Error naming the file and the line for a missing or unreadable file, a malformed `v`,
/// `vt` or face, a non-finite vertex coordinate, index 0 or an out-of-range index.
UvMesh read_uv_obj(const std::string& path);

/// read_uv_obj on an OBJ held in memory; `name` stands for the path in error messages.
UvMesh read_uv_obj_from_memory(const std::string& data, const std::string& name = "<memory>");

/// Builds the UvMesh of a result (see write_uv_obj for how corners are mapped). An output
/// triangle that is no mesh face (a fan triangle with a repeated corner, which repair drops, or
/// a triangle of a face repair skipped) gets at each corner a `vt` its vertex already has in a
/// chart: the chart that holds most of its corners, its face's own chart (of its kept
/// triangles) on a tie; a corner that chart lacks takes its vertex's `vt` in the vertex's
/// lowest mesh face, and a vertex in no mesh face another corner's `vt` (or, if none has one,
/// the first `vt` of the file). So it is a zero-area UV triangle on a real chart's vts and
/// never a UV island of its own.
/// `reorient` = false keeps the file's corner order, so a face repair reoriented has a UV
/// triangle that winds clockwise relative to the file's winding; true writes such a triangle as
/// its mesh face, (v0, vi+2, vi+1) (a dropped fan triangle turns with its face).
UvMesh make_uv_mesh(const Soup& soup, Mesh& mesh, const std::vector<int>& first_triangle,
                    bool reorient = false);

/// Writes a UvMesh as OBJ: `v`, `vt`, then `f v/vt v/vt v/vt` per triangle.
void write_uv_obj(const std::string& path, const UvMesh& uv_mesh);

/// OBJ with the input's own `v` lines (same order), then one `vt` per distinct (mesh vertex,
/// UV) pair, then the input's faces in input order (polygons as their fan triangles, as
/// `f v/vt ...`). UVs come from halfedge_uv(mesh); mesh faces map back through face_origin /
/// vertex_origin. `first_triangle[f]` is the mesh face of input face f's first kept fan
/// triangle, or -1 for a face that repair skipped (repair.hpp); the file still has every input
/// face and every fan triangle, those without a mesh face on UVs of a chart (make_uv_mesh).
void write_uv_obj(const std::string& path, const Soup& soup, Mesh& mesh,
                  const std::vector<int>& first_triangle, bool reorient = false);

/// Per output face (same order as write_uv_obj's `f` lines), its region id, one per line; a
/// dropped fan triangle gets its face's region, a skipped input face -1.
void write_region_ids(const std::string& path, const Soup& soup, Mesh& mesh,
                      const std::vector<int>& first_triangle);

/// ASCII PLY of the input vertices and the output triangles with a per-face color made from
/// face_region(mesh) (and a `region` int property), which MeshLab shows.
void write_region_ply(const std::string& path, const Soup& soup, Mesh& mesh,
                      const std::vector<int>& first_triangle);

/// The cut network as OBJ polylines: the input vertices that cut edges touch, and one `l a b`
/// per cut edge (edge_cut(mesh)), over input vertex indices through vertex_origin, each edge once.
void write_cut_polylines(const std::string& path, const Soup& soup, Mesh& mesh);

/// A distinct, deterministic color for a region id (golden-ratio hue walk).
void region_color(int region, std::uint8_t rgb[3]);

}  // namespace diskify
