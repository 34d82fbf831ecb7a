// Reading polygon soups from OBJ / OFF / PLY / STL: the choice of parser by extension, and the
// checks made for every format after parsing. The parsers have a file each.
//
// Which parser reads which format, and why (measured on OpenMesh 9.0, Debian 12): our own
// parsers for all four (obj.cpp, off.cpp, ply.cpp, stl.cpp), because OpenMesh's readers change
// the data, which read_soup's contract forbids: they drop vertices or faces, repeat faces of a
// truncated file or read an empty mesh without an error, read coordinates as float, and (PLY)
// misread layouts they do not know or allocate without bound on a hostile count (each file lists
// what was measured for its format). Our parsers read coordinates as double (PLY: as the
// property's declared type), keep every face verbatim (validated indices) and give one-line
// errors naming the file, the line and the cause.

#include "diskify/io.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "diskify/error.hpp"
#include "io/detail.hpp"

namespace diskify {
namespace {

namespace fs = std::filesystem;

using io_detail::fail;
using io_detail::lower;
using io_detail::non_finite_message;
using io_detail::ObjTexcoords;
using io_detail::read_obj;
using io_detail::read_off;
using io_detail::read_ply;
using io_detail::read_stl;

/// Reads the whole file after checking it exists, is a regular readable file and is non-empty.
std::string read_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) fail(ErrorCode::io, path, "no such file");
  if (fs::is_directory(st)) fail(ErrorCode::io, path, "is a directory, not a mesh file");
  if (!fs::is_regular_file(st)) fail(ErrorCode::io, path, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    fail(ErrorCode::io, path,
         std::string("cannot open for reading (") + std::strerror(errno) + ")");
  std::string data;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) fail(ErrorCode::io, path, "cannot determine the file size");
  in.seekg(0, std::ios::beg);
  data.resize(static_cast<std::size_t>(size));
  if (size > 0) in.read(&data[0], size);
  if (!in || in.gcount() != size) fail(ErrorCode::io, path, "read error");
  if (data.empty()) fail(ErrorCode::parse, path, "file is empty");
  return data;
}

/// Checks made for every format after parsing: at least one face, finite coordinates, indices
/// in range.
void validate_soup(const std::string& path, const Soup& soup) {
  if (soup.n_faces() == 0)
    fail(ErrorCode::invalid_input, path,
         "no faces (" + std::to_string(soup.n_vertices()) + " vertices, 0 faces)");
  for (std::size_t v = 0; v < soup.n_vertices(); ++v) {
    const Vec3& p = soup.points[v];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      fail(ErrorCode::invalid_input, path, non_finite_message(v, 0));
  }
  const long long n = static_cast<long long>(soup.n_vertices());
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* idx = soup.face(f);
    for (int k = 0; k < soup.degree(f); ++k) {
      if (idx[k] < 0)
        fail(
            ErrorCode::invalid_input, path,
            "face " + std::to_string(f) + " has a negative vertex index " + std::to_string(idx[k]));
      if (idx[k] >= n)
        fail(ErrorCode::invalid_input, path,
             "face " + std::to_string(f) + " references vertex " + std::to_string(idx[k]) +
                 " but the file has only " + std::to_string(n) + " vertices");
    }
  }
}

}  // namespace

Soup read_soup(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    fail(ErrorCode::io, path,
         "unsupported format '" + fs::path(path).extension().string() +
             "' (expected .obj, .off, .ply or .stl)");
  return read_soup_from_memory(read_file(path), ext.substr(1), path);
}

Soup read_soup_from_memory(const std::string& data, const std::string& format,
                           const std::string& name) {
  std::string ext = lower(format);
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  if (ext != "obj" && ext != "off" && ext != "ply" && ext != "stl")
    fail(ErrorCode::invalid_option, name,
         "unsupported format '" + format + "' (expected obj, off, ply or stl)");
  if (data.empty()) fail(ErrorCode::parse, name, "file is empty");
  Soup soup;
  if (ext == "obj")
    soup = read_obj(name, data);
  else if (ext == "off")
    soup = read_off(name, data);
  else if (ext == "ply")
    soup = read_ply(name, data);
  else
    soup = read_stl(name, data);
  validate_soup(name, soup);
  return soup;
}

UvMesh read_uv_obj(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext != ".obj")
    fail(ErrorCode::io, path,
         "unsupported format '" + fs::path(path).extension().string() +
             "' for a UV mesh (expected .obj)");
  return read_uv_obj_from_memory(read_file(path), path);
}

UvMesh read_uv_obj_from_memory(const std::string& data, const std::string& name) {
  ObjTexcoords tex;
  Soup soup = read_obj(name, data, &tex);
  UvMesh out;
  out.points = std::move(soup.points);
  out.uvs = std::move(tex.uvs);
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    const int* t = tex.corner_uv.data() + soup.face_offsets[f];
    for (int i = 1; i + 1 < soup.degree(f); ++i) {  // fan (v0, vi, vi+1), as everywhere else
      out.triangles.push_back({v[0], v[i], v[i + 1]});
      out.uv_triangles.push_back({t[0], t[i], t[i + 1]});
      out.region.push_back(-1);
    }
  }
  return out;
}

}  // namespace diskify
