// Writing Diskify's results: the UV OBJ (and the UvMesh it is made from), the region ids, the
// region-colored PLY and the cut polylines, each file written atomically.

// OpenMesh's VectorT default constructor leaves its values uninitialised, and GCC 12 at -O2
// may then warn inside OpenMesh::PropertyT<VectorT<double, N>>::push_back (instantiated by
// any use of the mesh), reporting a libstdc++ header line, depending on inlining. A false
// positive (the value is overwritten before use), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "io/detail.hpp"

namespace diskify {
namespace {

using io_detail::fail;

void append_double(std::string& out, double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip
  out.append(buf, r.ptr);
}

void append_int(std::string& out, long long x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

/// One output triangle: the input face it belongs to, its input corners in fan order and the
/// mesh face (invalid for a face that repair skipped).
struct OutputTriangle {
  std::size_t input_face;
  int corners[3];
  OpenMesh::FaceHandle face;
};

/// Calls `fn` for every output triangle in output order: input faces in order, each as its fan
/// triangles (v0, v_{i+1}, v_{i+2}). Faces with fewer than 3 corners produce no triangle.
template <class Fn>
void for_each_output_triangle(const std::string& path, const Soup& soup, Mesh& mesh,
                              const std::vector<int>& first_triangle, Fn&& fn) {
  if (first_triangle.size() != soup.n_faces())
    fail(ErrorCode::internal, path,
         "first_triangle has " + std::to_string(first_triangle.size()) + " entries for " +
             std::to_string(soup.n_faces()) + " input faces");
  auto origin = face_origin(mesh);
  const int n_mesh_faces = static_cast<int>(mesh.n_faces());
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    const int d = soup.degree(f);
    for (int i = 0; i + 2 < d; ++i) {
      OutputTriangle t{f, {v[0], v[i + 1], v[i + 2]}, OpenMesh::FaceHandle()};
      if (first_triangle[f] >= 0) {
        const int mf = first_triangle[f] + i;
        if (mf >= n_mesh_faces || origin[OpenMesh::FaceHandle(mf)] != static_cast<int>(f))
          fail(ErrorCode::internal, path,
               "mesh face " + std::to_string(mf) + " does not come from input face " +
                   std::to_string(f));
        t.face = OpenMesh::FaceHandle(mf);
      }
      fn(t);
    }
  }
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp-" + std::to_string(static_cast<long long>(::getpid()));
  auto failure = [&](const std::string& why) {
    std::remove(tmp.c_str());
    fail(ErrorCode::io, path, "cannot write (" + why + ")");
  };
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) failure("cannot create '" + tmp + "': " + std::strerror(errno));
  try {
    write(out);
  } catch (...) {
    out.close();
    std::remove(tmp.c_str());
    throw;
  }
  out.flush();
  if (!out) failure("write error on '" + tmp + "'");
  out.close();
  if (out.fail()) failure("cannot close '" + tmp + "'");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    failure("cannot rename '" + tmp + "': " + std::strerror(errno));
}

UvMesh make_uv_mesh(const Soup& soup, Mesh& mesh, const std::vector<int>& first_triangle) {
  const std::string path = "UV mesh";
  auto uv = halfedge_uv(mesh);
  auto vorigin = vertex_origin(mesh);
  auto region = face_region(mesh);

  // The vt index of every output corner, deduplicated per (mesh vertex, exact UV bits) and
  // numbered in order of first use. -1 marks a corner of a skipped face (the shared vt 0 0).
  struct Key {
    int vertex;
    std::uint64_t u, v;
    bool operator==(const Key& o) const { return vertex == o.vertex && u == o.u && v == o.v; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = std::uint64_t(k.vertex) * 0x9E3779B97F4A7C15ull;
      h ^= k.u + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
      h ^= k.v + 0x8CB92BA72F3D8DD7ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  UvMesh out;
  out.points = soup.points;
  std::unordered_map<Key, int, KeyHash> vt_of;
  bool needs_zero_vt = false;
  vt_of.reserve(mesh.n_vertices() + mesh.n_vertices() / 4);
  out.triangles.reserve(mesh.n_faces());
  out.uv_triangles.reserve(mesh.n_faces());
  out.region.reserve(mesh.n_faces());
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    std::array<int, 3> corners{}, vts{};
    for (int k = 0; k < 3; ++k) {
      const int c = t.corners[k];
      corners[k] = c;
      if (!t.face.is_valid()) {
        needs_zero_vt = true;
        vts[k] = -1;
        continue;
      }
      OpenMesh::HalfedgeHandle found;
      for (OpenMesh::HalfedgeHandle h : mesh.fh_range(t.face))
        if (vorigin[mesh.to_vertex_handle(h)] == c) found = h;
      if (!found.is_valid())
        fail(ErrorCode::internal, path,
             "mesh face " + std::to_string(t.face.idx()) + " has no corner from input vertex " +
                 std::to_string(c));
      const Vec2 p = uv[found];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
        fail(ErrorCode::internal, path,
             "non-finite UV at mesh face " + std::to_string(t.face.idx()));
      Key key{mesh.to_vertex_handle(found).idx(), 0, 0};
      std::memcpy(&key.u, &p[0], sizeof key.u);
      std::memcpy(&key.v, &p[1], sizeof key.v);
      auto it = vt_of.emplace(key, static_cast<int>(out.uvs.size())).first;
      if (it->second == static_cast<int>(out.uvs.size())) out.uvs.push_back(p);
      vts[k] = it->second;
    }
    out.triangles.push_back(corners);
    out.uv_triangles.push_back(vts);
    out.region.push_back(t.face.is_valid() ? region[t.face] : -1);
  });
  if (needs_zero_vt) {
    const int zero_vt = static_cast<int>(out.uvs.size());
    out.uvs.push_back(Vec2(0.0, 0.0));
    for (auto& t : out.uv_triangles)
      for (int& c : t)
        if (c < 0) c = zero_vt;
  }
  return out;
}

void write_uv_obj(const std::string& path, const UvMesh& m) {
  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf;
    buf.reserve(1 << 20);
    auto drain = [&](bool force) {
      if (force || buf.size() > (1u << 20)) {
        out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        buf.clear();
      }
    };
    buf += "# diskify\n";
    for (const Vec3& p : m.points) {
      buf += "v ";
      append_double(buf, p[0]);
      buf += ' ';
      append_double(buf, p[1]);
      buf += ' ';
      append_double(buf, p[2]);
      buf += '\n';
      drain(false);
    }
    for (const Vec2& t : m.uvs) {
      buf += "vt ";
      append_double(buf, t[0]);
      buf += ' ';
      append_double(buf, t[1]);
      buf += '\n';
      drain(false);
    }
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      buf += 'f';
      for (int k = 0; k < 3; ++k) {
        buf += ' ';
        append_int(buf, m.triangles[i][k] + 1);
        buf += '/';
        append_int(buf, m.uv_triangles[i][k] + 1);
      }
      buf += '\n';
      drain(false);
    }
    drain(true);
  });
}

void write_uv_obj(const std::string& path, const Soup& soup, Mesh& mesh,
                  const std::vector<int>& first_triangle) {
  write_uv_obj(path, make_uv_mesh(soup, mesh, first_triangle));
}

void write_cut_polylines(const std::string& path, const Soup& soup, Mesh& mesh) {
  auto cut = edge_cut(mesh);
  auto origin = vertex_origin(mesh);
  std::vector<std::pair<int, int>> edges;
  for (auto e : mesh.edges()) {
    if (!cut[e]) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const int a = origin[mesh.from_vertex_handle(h)], b = origin[mesh.to_vertex_handle(h)];
    edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int> local(soup.n_vertices(), -1), used;
  for (auto& [a, b] : edges)
    for (int v : {a, b})
      if (local[v] < 0) {
        local[v] = static_cast<int>(used.size());
        used.push_back(v);
      }
  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf = "# diskify cut network: " + std::to_string(edges.size()) + " edges\n";
    for (int v : used) {
      const Vec3& p = soup.points[v];
      buf += "v ";
      append_double(buf, p[0]);
      buf += ' ';
      append_double(buf, p[1]);
      buf += ' ';
      append_double(buf, p[2]);
      buf += '\n';
    }
    for (auto& [a, b] : edges) {
      buf += "l ";
      append_int(buf, local[a] + 1);
      buf += ' ';
      append_int(buf, local[b] + 1);
      buf += '\n';
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  });
}

void write_region_ids(const std::string& path, const Soup& soup, Mesh& mesh,
                      const std::vector<int>& first_triangle) {
  auto region = face_region(mesh);
  std::string buf;
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    append_int(buf, t.face.is_valid() ? region[t.face] : -1);
    buf += '\n';
  });
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  });
}

void write_region_ply(const std::string& path, const Soup& soup, Mesh& mesh,
                      const std::vector<int>& first_triangle) {
  auto region = face_region(mesh);
  std::string faces;
  std::size_t n_faces = 0;
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    const int r = t.face.is_valid() ? region[t.face] : -1;
    std::uint8_t rgb[3];
    region_color(r, rgb);
    faces += '3';
    for (int c : t.corners) {
      faces += ' ';
      append_int(faces, c);
    }
    for (std::uint8_t c : rgb) {
      faces += ' ';
      append_int(faces, c);
    }
    faces += ' ';
    append_int(faces, r);
    faces += '\n';
    ++n_faces;
  });
  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf =
        "ply\nformat ascii 1.0\ncomment diskify\nelement vertex " +
        std::to_string(soup.n_vertices()) +
        "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
        std::to_string(n_faces) +
        "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
        "property uchar blue\nproperty int region\nend_header\n";
    for (const Vec3& p : soup.points) {
      append_double(buf, p[0]);
      buf += ' ';
      append_double(buf, p[1]);
      buf += ' ';
      append_double(buf, p[2]);
      buf += '\n';
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    out.write(faces.data(), static_cast<std::streamsize>(faces.size()));
  });
}

void region_color(int region, std::uint8_t rgb[3]) {
  if (region < 0) {
    rgb[0] = rgb[1] = rgb[2] = 128;  // unassigned / skipped: gray
    return;
  }
  // Golden-ratio walk on the hue circle; saturation and value alternate a little so that
  // regions whose hues happen to be close still differ.
  const double golden = 0.618033988749894848;
  double hue = std::fmod(0.11 + golden * static_cast<double>(region), 1.0);
  const double s = (region % 2 == 0) ? 0.70 : 0.55;
  const double v = (region % 3 == 0) ? 0.95 : 0.80;
  hue *= 6.0;
  const int sector = static_cast<int>(hue) % 6;
  const double frac = hue - std::floor(hue);
  const double p = v * (1 - s), q = v * (1 - s * frac), t = v * (1 - s * (1 - frac));
  const double rgbf[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  const double* c = rgbf[sector];
  auto to_byte = [](double x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0));
  };
  for (int k = 0; k < 3; ++k) rgb[k] = to_byte(c[k]);
}

}  // namespace diskify
