#pragma once
// What the fuzz targets (fuzz/fuzz_*.cpp) check on every input, shared with the regression test
// that replays the checked-in inputs (tests/test_fuzz_regressions.cpp). Each check returns ""
// when the library kept its contract on the input, else what it broke; a crash, a sanitizer
// report or an uncaught exception other than diskify::Error is a failure of its own.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/mesh.hpp"
#include "diskify/topology.hpp"

namespace diskify_fuzz {

/// The largest input the pipeline target unwraps, so that one execution stays in milliseconds.
constexpr std::size_t max_pipeline_faces = 256;
constexpr std::size_t max_pipeline_vertices = 512;
constexpr std::size_t max_pipeline_corners = 2048;

/// A diskify::Error must be one clear line that names the input.
inline std::string check_error_message(const diskify::Error& e, const std::string& name) {
  const std::string what = e.what();
  if (what.empty()) return "empty error message";
  if (what.find('\n') != std::string::npos) return "error message has several lines: " + what;
  if (what.size() > 1000) return "error message longer than 1000 bytes: " + what.substr(0, 200);
  if (what.rfind(name + ": ", 0) != 0) return "error message does not name the input: " + what;
  return "";
}

/// read_soup's contract on what it returns: at least one face, finite coordinates, face offsets
/// that start at 0 and never decrease, and indices in range.
inline std::string check_soup(const diskify::Soup& soup) {
  if (soup.n_faces() == 0) return "soup without faces";
  if (soup.face_offsets.front() != 0) return "face_offsets[0] != 0";
  if (soup.face_offsets.back() < 0 ||
      static_cast<std::size_t>(soup.face_offsets.back()) != soup.face_indices.size())
    return "face_offsets.back() != face_indices.size()";
  for (std::size_t f = 0; f < soup.n_faces(); ++f)
    if (soup.face_offsets[f + 1] < soup.face_offsets[f]) return "decreasing face_offsets";
  for (const int i : soup.face_indices)
    if (i < 0 || static_cast<std::size_t>(i) >= soup.n_vertices())
      return "index " + std::to_string(i) + " out of range";
  for (const auto& p : soup.points)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      return "non-finite coordinate";
  return "";
}

/// One reader on one input: a soup that keeps the contract, or a clear diskify::Error.
inline std::string check_reader(const std::string& data, const std::string& format) {
  const std::string name = "fuzz." + format;
  try {
    return check_soup(diskify::read_soup_from_memory(data, format, name));
  } catch (const diskify::Error& e) {
    return check_error_message(e, name);
  }
}

/// read_uv_obj on one input: a mesh whose triangles index its points and whose corners index
/// its uvs (or are -1), or a clear diskify::Error.
inline std::string check_uv_reader(const std::string& data) {
  const std::string name = "fuzz.obj";
  try {
    const diskify::UvMesh m = diskify::read_uv_obj_from_memory(data, name);
    if (m.uv_triangles.size() != m.triangles.size() || m.region.size() != m.triangles.size())
      return "UvMesh arrays of different lengths";
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int v = m.triangles[t][std::size_t(k)], u = m.uv_triangles[t][std::size_t(k)];
        if (v < 0 || std::size_t(v) >= m.points.size()) return "vertex index out of range";
        if (u < -1 || (u >= 0 && std::size_t(u) >= m.uvs.size())) return "uv index out of range";
      }
    for (const auto& p : m.points)
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        return "non-finite coordinate";
    return "";
  } catch (const diskify::Error& e) {
    return check_error_message(e, name);
  }
}

/// The pipeline input: the first byte picks the format (bits 0-1: obj off ply stl), the
/// pipeline (bit 2), the method (bits 3-5, modulo 5) and the boundary (bits 6-7); the second the
/// packer (bits 0-1: grid skyline horizon horizon), its resolution (bits 2-3: 32 << n texels, so
/// that packing stays fast), padding (bits 4-5: 0-3 texels) and orientations (bits 6-7: 1 2 4
/// 4); the rest is the file.
struct PipelineInput {
  std::string format;
  diskify::AtlasOptions options;
  std::string file;
};

inline PipelineInput pipeline_input(const std::uint8_t* data, std::size_t size) {
  static const char* const formats[] = {"obj", "off", "ply", "stl"};
  static const diskify::ParamMethod methods[] = {
      diskify::ParamMethod::tutte, diskify::ParamMethod::mvc,  diskify::ParamMethod::harmonic,
      diskify::ParamMethod::lscm,  diskify::ParamMethod::arap, diskify::ParamMethod::slim};
  static const diskify::BoundaryShape boundaries[] = {
      diskify::BoundaryShape::rounded, diskify::BoundaryShape::circle,
      diskify::BoundaryShape::square, diskify::BoundaryShape::ellipse};
  PipelineInput in;
  const std::uint8_t selector = size > 0 ? data[0] : 0;
  in.format = formats[selector & 3];
  in.options.pipeline = (selector >> 2) & 1 ? diskify::Pipeline::cut : diskify::Pipeline::segment;
  in.options.parameterize.method = methods[((selector >> 3) & 7) % 6];
  if (in.options.parameterize.method == diskify::ParamMethod::slim)
    in.options.split.max_distortion = 0.5;  // as the tools' default
  in.options.parameterize.boundary = boundaries[(selector >> 6) & 3];
  static const diskify::PackMethod packers[] = {
      diskify::PackMethod::grid, diskify::PackMethod::skyline, diskify::PackMethod::horizon,
      diskify::PackMethod::horizon};
  static const int orientations[] = {1, 2, 4, 4};
  const std::uint8_t packing = size > 1 ? data[1] : 0;
  in.options.pack.method = packers[packing & 3];
  in.options.pack.resolution = 32 << ((packing >> 2) & 3);
  in.options.pack.padding = double((packing >> 4) & 3);
  in.options.pack.orientations = orientations[(packing >> 6) & 3];
  in.options.pack.rotations = 8;  // grid: fewer angles than the default 90, for speed
  if (size > 2) in.file.assign(reinterpret_cast<const char*>(data) + 2, size - 2);
  return in;
}

/// make_atlas's contract on its result: every face in a chart, every chart a disk, every UV
/// finite and in [0,1]^2.
inline std::string check_atlas(diskify::AtlasResult& result) {
  diskify::Mesh& mesh = result.repaired.mesh;
  auto region = diskify::face_region(mesh);
  std::vector<int> labels(mesh.n_faces());
  int regions = 0;
  for (auto f : mesh.faces()) {
    labels[std::size_t(f.idx())] = region[f];
    if (region[f] < 0) return "face " + std::to_string(f.idx()) + " has no chart";
    regions = std::max(regions, region[f] + 1);
  }
  const auto bad = diskify::non_disk_regions(mesh, labels, regions);
  if (!bad.empty()) return "chart " + std::to_string(bad.front()) + " is not a disk";
  auto uv = diskify::halfedge_uv(mesh);
  for (auto f : mesh.faces())
    for (auto h : mesh.fh_range(f)) {
      const diskify::Vec2 q = uv[h];
      if (!std::isfinite(q[0]) || !std::isfinite(q[1])) return "non-finite UV";
      if (q[0] < -1e-9 || q[0] > 1.0 + 1e-9 || q[1] < -1e-9 || q[1] > 1.0 + 1e-9)
        return "UV outside the unit square";
    }
  return "";
}

/// The whole pipeline on a small input: read, then (if the soup is within the bounds) repair,
/// segment or cut, parameterize, squeeze, pack and build the output mesh; the charts must be
/// disks with finite UVs in [0,1]^2, the only error allowed is input that has no usable face, a
/// second run must give the same atlas, and the OBJ written to `scratch` (a file path, unless
/// empty) must read back as the same mesh.
inline std::string check_pipeline(const std::uint8_t* data, std::size_t size,
                                  const std::string& scratch) {
  const PipelineInput in = pipeline_input(data, size);
  diskify::Soup soup;
  try {
    soup = diskify::read_soup_from_memory(in.file, in.format, "fuzz." + in.format);
  } catch (const diskify::Error&) {
    return "";  // the reader targets check its errors
  }
  if (soup.n_faces() > max_pipeline_faces || soup.n_vertices() > max_pipeline_vertices ||
      soup.face_indices.size() > max_pipeline_corners)
    return "";
  diskify::AtlasResult result;
  try {
    diskify::make_atlas(soup, in.options, result);
  } catch (const diskify::Error& e) {
    const std::string what = e.what();
    if (e.code() == diskify::ErrorCode::invalid_input && what.rfind("no usable faces", 0) == 0)
      return "";
    return std::string("make_atlas failed (") + diskify::to_string(e.code()) + "): " + what;
  }
  const std::string contract = check_atlas(result);
  if (!contract.empty()) return contract;
  const diskify::UvMesh out = diskify::atlas_uv_mesh(soup, result);
  // Same input, same options: the same atlas.
  {
    diskify::AtlasResult again;
    diskify::make_atlas(soup, in.options, again);
    const diskify::UvMesh out2 = diskify::atlas_uv_mesh(soup, again);
    if (out2.uvs != out.uvs || out2.uv_triangles != out.uv_triangles || out2.region != out.region)
      return "two runs on the same input give different atlases";
  }
  if (!scratch.empty()) {
    diskify::write_uv_obj(scratch, out);
    const diskify::UvMesh back = diskify::read_uv_obj(scratch);
    if (back.points != out.points || back.uvs != out.uvs || back.triangles != out.triangles ||
        back.uv_triangles != out.uv_triangles)
      return "the written OBJ reads back differently";
  }
  return "";
}

}  // namespace diskify_fuzz
