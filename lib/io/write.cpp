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

#include "detail/union_find.hpp"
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

/// One output triangle: the input face it belongs to, its input corners in fan order, its mesh
/// face (invalid for a fan triangle with a repeated corner, which repair drops, and for every
/// triangle of a face that repair skipped), and the mesh face and corners of its input face's
/// first kept fan triangle (invalid for a skipped face).
struct OutputTriangle {
  std::size_t input_face;
  int corners[3];
  OpenMesh::FaceHandle face;
  OpenMesh::FaceHandle reference;
  int reference_corners[3];
};

bool distinct(int a, int b, int c) {
  return a != b && b != c && c != a;
}

/// Calls `fn` for every output triangle in output order: input faces in order, each as its fan
/// triangles (v0, v_{i+1}, v_{i+2}). Faces with fewer than 3 corners produce no triangle. The
/// kept fan triangles (three distinct corners) of face f are mesh faces first_triangle[f],
/// first_triangle[f] + 1, ... (repair.hpp).
template <class Fn>
void for_each_output_triangle(const std::string& path, const Soup& soup, Mesh& mesh,
                              const std::vector<int>& first_triangle, Fn&& fn) {
  if (first_triangle.size() != soup.n_faces())
    fail(ErrorCode::internal, path,
         "first_triangle has " + std::to_string(first_triangle.size()) + " entries for " +
             std::to_string(soup.n_faces()) + " input faces");
  auto origin = face_origin(mesh);
  const int n_mesh_faces = static_cast<int>(mesh.n_faces());
  auto mesh_face = [&](std::size_t f, int mf) {
    if (mf >= n_mesh_faces || origin[OpenMesh::FaceHandle(mf)] != static_cast<int>(f))
      fail(ErrorCode::internal, path,
           "mesh face " + std::to_string(mf) + " does not come from input face " +
               std::to_string(f));
    return OpenMesh::FaceHandle(mf);
  };
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    const int d = soup.degree(f);
    const int first = d >= 3 ? first_triangle[f] : -1;
    OutputTriangle t{f, {-1, -1, -1}, OpenMesh::FaceHandle(), OpenMesh::FaceHandle(), {-1, -1, -1}};
    if (first >= 0) {
      t.reference = mesh_face(f, first);
      int i = 0;
      while (i + 2 < d && !distinct(v[0], v[i + 1], v[i + 2])) ++i;
      if (i + 2 == d)
        fail(ErrorCode::internal, path,
             "input face " + std::to_string(f) + " has a mesh face but no proper fan triangle");
      t.reference_corners[0] = v[0];
      t.reference_corners[1] = v[i + 1];
      t.reference_corners[2] = v[i + 2];
    }
    int kept = 0;
    for (int i = 0; i + 2 < d; ++i) {
      t.corners[0] = v[0];
      t.corners[1] = v[i + 1];
      t.corners[2] = v[i + 2];
      t.face = first >= 0 && distinct(v[0], v[i + 1], v[i + 2]) ? mesh_face(f, first + kept++)
                                                                : OpenMesh::FaceHandle();
      fn(t);
    }
  }
}

/// Region of an output triangle: its mesh face's, else its input face's first kept triangle's,
/// else -1 (a skipped face).
int output_region(const OutputTriangle& t, OpenMesh::FProp<int>& region) {
  if (t.face.is_valid()) return region[t.face];
  if (t.reference.is_valid()) return region[t.reference];
  return -1;
}

using detail::UnionFind;

bool same_bits(const Vec2& a, const Vec2& b) {
  return std::memcmp(&a, &b, sizeof(Vec2)) == 0;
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

UvMesh make_uv_mesh(const Soup& soup, Mesh& mesh, const std::vector<int>& first_triangle,
                    bool reorient) {
  const std::string path = "UV mesh";
  auto uv = halfedge_uv(mesh);
  auto vorigin = vertex_origin(mesh);
  auto region = face_region(mesh);

  // The vt index of every output corner, deduplicated per (mesh vertex, exact UV bits) and
  // numbered in order of first use.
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
  vt_of.reserve(mesh.n_vertices() + mesh.n_vertices() / 4);
  out.triangles.reserve(mesh.n_faces());
  out.uv_triangles.reserve(mesh.n_faces());
  out.region.reserve(mesh.n_faces());
  // The vt of corner halfedge h (its to-vertex in its face).
  auto vt_at = [&](OpenMesh::HalfedgeHandle h) {
    const Vec2 p = uv[h];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
      fail(ErrorCode::internal, path,
           "non-finite UV at mesh face " + std::to_string(mesh.face_handle(h).idx()));
    Key key{mesh.to_vertex_handle(h).idx(), 0, 0};
    std::memcpy(&key.u, &p[0], sizeof key.u);
    std::memcpy(&key.v, &p[1], sizeof key.v);
    auto it = vt_of.emplace(key, static_cast<int>(out.uvs.size())).first;
    if (it->second == static_cast<int>(out.uvs.size())) out.uvs.push_back(p);
    return it->second;
  };
  // The halfedge of `face` that points at a vertex from input vertex c, or invalid.
  auto corner = [&](OpenMesh::FaceHandle face, int c) {
    OpenMesh::HalfedgeHandle found;
    for (OpenMesh::HalfedgeHandle h : mesh.fh_range(face))
      if (vorigin[mesh.to_vertex_handle(h)] == c) found = h;
    return found;
  };
  // Whether the mesh face's cycle runs corners[0] -> corners[2] -> corners[1] (repair reoriented
  // it).
  auto reversed = [&](OpenMesh::FaceHandle face, const int* corners) {
    const OpenMesh::HalfedgeHandle h = corner(face, corners[0]);
    return vorigin[mesh.to_vertex_handle(mesh.next_halfedge_handle(h))] != corners[1];
  };

  // Output triangles without a mesh face (dropped fan triangles, skipped faces) get their UVs
  // after this pass, from the charts.
  struct Pending {
    std::size_t triangle, input_face;
    OpenMesh::FaceHandle reference;
  };
  std::vector<Pending> pending;
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    std::array<int, 3> corners{}, vts{-1, -1, -1};
    for (int k = 0; k < 3; ++k) corners[k] = t.corners[k];
    // With reorient, a reoriented face is written as its mesh face, (v0, v2, v1), and a dropped
    // fan triangle turns with its face (its first kept triangle). Corners are numbered in the
    // order written.
    if (reorient &&
        (t.face.is_valid() ? reversed(t.face, t.corners)
                           : t.reference.is_valid() && reversed(t.reference, t.reference_corners)))
      std::swap(corners[1], corners[2]);
    if (t.face.is_valid()) {
      for (int k = 0; k < 3; ++k) {
        const OpenMesh::HalfedgeHandle h = corner(t.face, corners[k]);
        if (!h.is_valid())
          fail(ErrorCode::internal, path,
               "mesh face " + std::to_string(t.face.idx()) + " has no corner from input vertex " +
                   std::to_string(corners[k]));
        vts[k] = vt_at(h);
      }
    } else {
      pending.push_back({out.triangles.size(), t.input_face, t.reference});
    }
    out.triangles.push_back(corners);
    out.uv_triangles.push_back(vts);
    out.region.push_back(output_region(t, region));
  });

  if (!pending.empty()) {
    // Charts: mesh faces joined across mesh edges whose two sides carry the same UVs (so they
    // share a UV edge: count_charts' components).
    UnionFind chart(mesh.n_faces());
    for (auto e : mesh.edges()) {
      if (mesh.is_boundary(e)) continue;
      const auto h = mesh.halfedge_handle(e, 0), o = mesh.halfedge_handle(e, 1);
      // to(h) has uv[h] on h's side and uv[prev(o)] on o's; from(h) has uv[prev(h)] and uv[o].
      if (same_bits(uv[h], uv[mesh.prev_halfedge_handle(o)]) &&
          same_bits(uv[o], uv[mesh.prev_halfedge_handle(h)]))
        chart.unite(mesh.face_handle(h).idx(), mesh.face_handle(o).idx());
    }
    // The corners of the input vertices the pending triangles use: per (vertex, chart) the one
    // in the lowest mesh face, and per vertex the one in its lowest mesh face.
    std::vector<char> needed(soup.n_vertices(), 0);
    for (const Pending& p : pending)
      for (int c : out.triangles[p.triangle]) needed[std::size_t(c)] = 1;
    std::unordered_map<std::uint64_t, int> in_chart;  // (vertex, chart root) -> halfedge
    std::unordered_map<int, int> lowest;              // vertex -> halfedge
    for (auto f : mesh.faces())
      for (OpenMesh::HalfedgeHandle h : mesh.fh_range(f)) {
        const int c = vorigin[mesh.to_vertex_handle(h)];
        if (!needed[std::size_t(c)]) continue;
        const std::uint64_t key =
            (std::uint64_t(std::uint32_t(c)) << 32) | std::uint32_t(chart.find(f.idx()));
        in_chart.emplace(key, h.idx());
        lowest.emplace(c, h.idx());
      }
    auto held = [&](int c, int root) {
      auto it = in_chart.find((std::uint64_t(std::uint32_t(c)) << 32) | std::uint32_t(root));
      return it == in_chart.end() ? -1 : it->second;
    };
    // A vt that a chart triangle uses, for corners whose vertex is in no mesh face.
    int any_vt = -1, any_region = -1;
    for (std::size_t i = 0; i < out.triangles.size() && any_vt < 0; ++i)
      if (out.uv_triangles[i][0] >= 0) any_vt = out.uv_triangles[i][0], any_region = out.region[i];

    auto origin = face_origin(mesh);
    std::size_t cached_face = std::size_t(-1);
    std::vector<int> face_charts;  // the charts of cached_face's first kept triangles
    for (const Pending& p : pending) {
      if (p.input_face != cached_face) {
        cached_face = p.input_face;
        face_charts.clear();
        if (p.reference.is_valid()) {
          for (int mf = p.reference.idx();
               mf < static_cast<int>(mesh.n_faces()) &&
               origin[OpenMesh::FaceHandle(mf)] == int(p.input_face) && face_charts.size() < 8;
               ++mf) {
            const int root = chart.find(mf);
            if (std::find(face_charts.begin(), face_charts.end(), root) == face_charts.end())
              face_charts.push_back(root);
          }
        }
      }
      const std::array<int, 3>& corners = out.triangles[p.triangle];
      // Candidate charts: the face's own, then those of each corner's lowest mesh face; the one
      // holding the most distinct corners wins, the first on ties.
      std::vector<int> candidates = face_charts;
      for (int c : corners) {
        auto it = lowest.find(c);
        if (it != lowest.end())
          candidates.push_back(
              chart.find(mesh.face_handle(OpenMesh::HalfedgeHandle(it->second)).idx()));
      }
      int best = -1, best_score = 0;
      for (int root : candidates) {
        int score = 0;
        for (int k = 0; k < 3; ++k) {
          bool repeat = false;
          for (int l = 0; l < k; ++l) repeat = repeat || corners[l] == corners[k];
          if (!repeat && held(corners[k], root) >= 0) ++score;
        }
        if (score > best_score) best = root, best_score = score;
      }
      std::array<int, 3>& vts = out.uv_triangles[p.triangle];
      int region_of = -1;
      for (int k = 0; k < 3; ++k) {
        int h = best >= 0 ? held(corners[k], best) : -1;
        if (h < 0) {
          auto it = lowest.find(corners[k]);
          if (it != lowest.end()) h = it->second;
        }
        if (h < 0) continue;
        const OpenMesh::HalfedgeHandle hh(h);
        vts[k] = vt_at(hh);
        if (region_of < 0) region_of = region[mesh.face_handle(hh)];
      }
      // Corners whose vertex is in no mesh face share a resolved corner's vt.
      int fallback = -1;
      for (int k = 0; k < 3 && fallback < 0; ++k) fallback = vts[k];
      if (fallback < 0) {
        if (any_vt < 0)
          fail(ErrorCode::internal, path, "no output triangle has a mesh face to take UVs from");
        fallback = any_vt, region_of = any_region;
      }
      for (int& v : vts)
        if (v < 0) v = fallback;
      if (out.region[p.triangle] < 0) out.region[p.triangle] = region_of;
    }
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
                  const std::vector<int>& first_triangle, bool reorient) {
  write_uv_obj(path, make_uv_mesh(soup, mesh, first_triangle, reorient));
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
    append_int(buf, output_region(t, region));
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
    const int r = output_region(t, region);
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
