#pragma once
/// \file export.hpp
/// Writing a result (a UvMesh, see io.hpp) as glTF 2.0, as PLY with UVs and a chart id, or as
/// a picture of its UV layout (SVG or PNG). Every file is written through
/// write_file_atomically: a failed write leaves no partial file.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "diskify/io.hpp"

namespace diskify {

/// The mesh with its vertices split at seams: one vertex per distinct (input vertex, UV index,
/// chart) of the UvMesh's corners, numbered in order of first use over the triangles, so every
/// vertex has one position, one UV and one chart. A corner without a UV (index -1, as
/// read_uv_obj gives) gets UV (0, 0).
struct SplitMesh {
  std::vector<int> point;                     ///< per vertex: index into UvMesh::points
  std::vector<Vec2> uv;                       ///< per vertex
  std::vector<int> chart;                     ///< per vertex: the region of its triangles
  std::vector<std::array<int, 3>> triangles;  ///< per UvMesh triangle, same order
};

/// Splits `mesh` at its seams (see SplitMesh). Throws diskify::Error(invalid_input) for
/// out-of-range indices, non-finite UVs or a region list of the wrong length.
SplitMesh split_at_seams(const UvMesh& mesh);

/// glTF 2.0: one mesh, one triangle primitive over the split vertices, with POSITION (float
/// vec3, with min / max), TEXCOORD_0 (float vec2), the custom attribute _CHART_ID (float scalar,
/// the region id of the vertex's triangles, exact up to 2^24; -1 for repair's skipped faces)
/// and uint32 indices; no material. glTF puts the texture origin at the top-left, so TEXCOORD_0
/// holds (u, 1 - v) of Diskify's (u, v): the texture looks the same as with the OBJ. `binary`
/// writes a .glb (the buffer in its BIN chunk), otherwise a .gltf with the buffer embedded as a
/// base64 data URI (one self-contained file). Written through tinygltf.
void write_gltf(const std::string& path, const UvMesh& mesh, bool binary);

enum class PlyUv {
  per_vertex,  ///< vertices split at seams (SplitMesh), with `property float s` / `t` (the
               ///< names MeshLab and Blender read as per-vertex texture coordinates)
  per_corner   ///< the input's vertices, and per face `property list uchar float texcoord`
               ///< (u0 v0 u1 v1 u2 v2), MeshLab's per-wedge texture coordinates
};

struct PlyOptions {
  PlyUv uv = PlyUv::per_vertex;  ///< where the UVs go
  bool binary = false;           ///< binary_little_endian instead of ascii
};

/// PLY: vertices (`double x, y, z`, plus `s, t` per vertex), triangles
/// (`list uchar int vertex_indices`, plus `texcoord` per corner) and a per-face `int chart`
/// (the region id, -1 for repair's skipped faces). UVs are Diskify's (u, v), origin bottom-left.
void write_ply_uv(const std::string& path, const UvMesh& mesh, const PlyOptions& options = {});

struct LayoutOptions {
  int size = 1024;    ///< picture side in pixels (SVG: user units), 16 .. 16384
  bool edges = true;  ///< draw every triangle's edges in a darker shade of its chart's color
};

/// A picture of the UV layout: the unit square (outlined, white background) with every triangle
/// filled in its chart's region_color, u to the right and v up. The format follows the
/// extension: `.svg` (one `<g>` per chart holding one `<polygon>` per triangle) or `.png`
/// (rasterized, pixel centres inside a triangle take its color; 8-bit RGB through
/// stb_image_write). Anything else throws diskify::Error(invalid_option).
void write_uv_layout(const std::string& path, const UvMesh& mesh,
                     const LayoutOptions& options = {});

/// An 8-bit RGB picture, rows from the top.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes
};

/// Writes an image as an 8-bit RGB PNG (stb_image_write), atomically (write_file_atomically).
/// Throws diskify::Error(invalid_input) for an image whose size does not match its bytes and
/// Error(io) when encoding or writing fails.
void write_png(const std::string& path, const Image& image);

/// Writes a result in the format its extension names (case-insensitive): `.obj`
/// (write_uv_obj), `.gltf` / `.glb` (write_gltf), `.ply` (write_ply_uv, per-vertex UVs, ascii).
/// Any other extension throws diskify::Error(invalid_option) naming it.
void write_result(const std::string& path, const UvMesh& mesh);

}  // namespace diskify
