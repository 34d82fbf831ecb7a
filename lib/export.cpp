/// \file export.cpp
/// glTF 2.0 (through tinygltf), PLY with UVs, and SVG / PNG pictures of the UV layout.

#include "diskify/export.hpp"

#include <stb/stb_image_write.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "diskify/error.hpp"

namespace diskify {
namespace {

[[noreturn]] void fail(ErrorCode code, const std::string& path, const std::string& why) {
  throw Error(code, path + ": " + why);
}

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

template <class T>
void append_number(std::string& out, T x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

/// Fixed-point with up to 3 decimals (pictures only).
void append_fixed(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, std::round(x * 1000.0) / 1000.0,
                               std::chars_format::fixed);
  out.append(buf, r.ptr);
}

bool host_is_little_endian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

/// Little-endian bytes of a value, whatever the host's byte order.
template <class T>
void append_le(std::string& out, T x) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &x, sizeof(T));
  if (!host_is_little_endian()) std::reverse(raw, raw + sizeof(T));
  out.append(reinterpret_cast<const char*>(raw), sizeof(T));
}

Vec2 corner_uv(const UvMesh& mesh, int index) {
  return index < 0 ? Vec2(0.0, 0.0) : mesh.uvs[index];
}

/// Index and value checks shared by every writer.
void validate(const std::string& path, const UvMesh& mesh) {
  if (mesh.uv_triangles.size() != mesh.triangles.size())
    fail(ErrorCode::invalid_input, path,
         "UV mesh has " + std::to_string(mesh.uv_triangles.size()) + " UV triangles for " +
             std::to_string(mesh.triangles.size()) + " triangles");
  if (mesh.region.size() != mesh.triangles.size())
    fail(ErrorCode::invalid_input, path,
         "UV mesh has " + std::to_string(mesh.region.size()) + " region ids for " +
             std::to_string(mesh.triangles.size()) + " triangles");
  const long long np = static_cast<long long>(mesh.points.size());
  const long long nt = static_cast<long long>(mesh.uvs.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k], w = mesh.uv_triangles[t][k];
      if (v < 0 || v >= np)
        fail(ErrorCode::invalid_input, path,
             "triangle " + std::to_string(t) + " has vertex index " + std::to_string(v) +
                 " out of range (" + std::to_string(np) + " vertices)");
      if (w < -1 || w >= nt)
        fail(ErrorCode::invalid_input, path,
             "triangle " + std::to_string(t) + " has UV index " + std::to_string(w) +
                 " out of range (" + std::to_string(nt) + " UVs)");
      const Vec2 q = corner_uv(mesh, w);
      if (!std::isfinite(q[0]) || !std::isfinite(q[1]))
        fail(ErrorCode::invalid_input, path,
             "triangle " + std::to_string(t) + " has a non-finite UV");
    }
  for (const Vec3& p : mesh.points)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      fail(ErrorCode::invalid_input, path, "UV mesh has a non-finite vertex coordinate");
}

// ------------------------------------------------------------------------------------------------
// glTF

void write_gltf_checked(const std::string& path, const UvMesh& mesh, bool binary) {
  if (mesh.triangles.empty()) fail(ErrorCode::invalid_input, path, "no triangles to write");
  const SplitMesh split = split_at_seams(mesh);
  const std::size_t nv = split.point.size(), nt = split.triangles.size();
  if (nv > std::numeric_limits<std::uint32_t>::max())
    fail(ErrorCode::invalid_input, path, "too many vertices for glTF");

  // One buffer: positions | texcoords | chart ids | indices (every block 4-byte aligned).
  std::vector<unsigned char> data;
  auto push = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    data.insert(data.end(), b, b + n);
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> lo(3, inf), hi(3, -inf);
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = mesh.points[split.point[v]];
    for (int d = 0; d < 3; ++d) {
      const float x = static_cast<float>(p[d]);
      push(&x, sizeof x);
      lo[d] = std::min(lo[d], static_cast<double>(x));
      hi[d] = std::max(hi[d], static_cast<double>(x));
    }
  }
  const std::size_t texcoord_offset = data.size();
  for (std::size_t v = 0; v < nv; ++v) {
    const float st[2] = {static_cast<float>(split.uv[v][0]),
                         static_cast<float>(1.0 - split.uv[v][1])};  // glTF: v down
    push(st, sizeof st);
  }
  const std::size_t chart_offset = data.size();
  for (std::size_t v = 0; v < nv; ++v) {
    const float c = static_cast<float>(split.chart[v]);
    push(&c, sizeof c);
  }
  const std::size_t index_offset = data.size();
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = static_cast<std::uint32_t>(split.triangles[t][k]);
      push(&i, sizeof i);
    }

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "diskify";
  tinygltf::Buffer buffer;
  buffer.data = std::move(data);
  const std::size_t total = buffer.data.size();
  model.buffers.push_back(std::move(buffer));

  auto add_view = [&](std::size_t offset, std::size_t length, int target) {
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = length;
    view.target = target;
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
  };
  auto add_accessor = [&](int view, int component, int type, std::size_t count) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = 0;
    a.componentType = component;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  };
  const int position = add_accessor(add_view(0, texcoord_offset, TINYGLTF_TARGET_ARRAY_BUFFER),
                                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
  model.accessors[position].minValues = lo;
  model.accessors[position].maxValues = hi;
  const int texcoord = add_accessor(
      add_view(texcoord_offset, chart_offset - texcoord_offset, TINYGLTF_TARGET_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
  const int chart = add_accessor(
      add_view(chart_offset, index_offset - chart_offset, TINYGLTF_TARGET_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, nv);
  const int indices = add_accessor(
      add_view(index_offset, total - index_offset, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 3 * nt);

  tinygltf::Primitive primitive;
  primitive.attributes["POSITION"] = position;
  primitive.attributes["TEXCOORD_0"] = texcoord;
  primitive.attributes["_CHART_ID"] = chart;
  primitive.indices = indices;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh gmesh;
  gmesh.name = "diskify";
  gmesh.primitives.push_back(primitive);
  model.meshes.push_back(gmesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  write_file_atomically(path, [&](std::ostream& out) {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/!binary, binary))
      fail(ErrorCode::io, path, "tinygltf could not write the model");
  });
}

// ------------------------------------------------------------------------------------------------
// PLY

void write_ply_checked(const std::string& path, const UvMesh& mesh, const PlyOptions& options) {
  const bool per_vertex = options.uv == PlyUv::per_vertex;
  SplitMesh split;
  if (per_vertex) split = split_at_seams(mesh);
  const std::size_t nv = per_vertex ? split.point.size() : mesh.points.size();
  const std::size_t nt = mesh.triangles.size();

  std::string header = "ply\nformat ";
  header += options.binary ? "binary_little_endian" : "ascii";
  header += " 1.0\ncomment diskify: UVs with origin bottom-left, chart = region id\n";
  header += "element vertex " + std::to_string(nv) +
            "\nproperty double x\nproperty double y\nproperty double z\n";
  if (per_vertex) header += "property float s\nproperty float t\n";
  header += "element face " + std::to_string(nt) + "\nproperty list uchar int vertex_indices\n";
  if (!per_vertex) header += "property list uchar float texcoord\n";
  header += "property int chart\nend_header\n";

  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf = header;
    auto drain = [&](bool force) {
      if (force || buf.size() > (1u << 20)) {
        out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        buf.clear();
      }
    };
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3& p = mesh.points[per_vertex ? split.point[v] : static_cast<int>(v)];
      if (options.binary) {
        for (int d = 0; d < 3; ++d) append_le(buf, p[d]);
        if (per_vertex)
          for (int d = 0; d < 2; ++d) append_le(buf, static_cast<float>(split.uv[v][d]));
      } else {
        for (int d = 0; d < 3; ++d) {
          if (d) buf += ' ';
          append_number(buf, p[d]);
        }
        if (per_vertex)
          for (int d = 0; d < 2; ++d) {
            buf += ' ';
            append_number(buf, static_cast<float>(split.uv[v][d]));
          }
        buf += '\n';
      }
      drain(false);
    }
    for (std::size_t t = 0; t < nt; ++t) {
      const std::array<int, 3>& tri = per_vertex ? split.triangles[t] : mesh.triangles[t];
      if (options.binary) {
        append_le(buf, static_cast<std::uint8_t>(3));
        for (int c : tri) append_le(buf, static_cast<std::int32_t>(c));
        if (!per_vertex) {
          append_le(buf, static_cast<std::uint8_t>(6));
          for (int k = 0; k < 3; ++k) {
            const Vec2 q = corner_uv(mesh, mesh.uv_triangles[t][k]);
            append_le(buf, static_cast<float>(q[0]));
            append_le(buf, static_cast<float>(q[1]));
          }
        }
        append_le(buf, static_cast<std::int32_t>(mesh.region[t]));
      } else {
        buf += '3';
        for (int c : tri) {
          buf += ' ';
          append_number(buf, c);
        }
        if (!per_vertex) {
          buf += " 6";
          for (int k = 0; k < 3; ++k) {
            const Vec2 q = corner_uv(mesh, mesh.uv_triangles[t][k]);
            buf += ' ';
            append_number(buf, static_cast<float>(q[0]));
            buf += ' ';
            append_number(buf, static_cast<float>(q[1]));
          }
        }
        buf += ' ';
        append_number(buf, mesh.region[t]);
        buf += '\n';
      }
      drain(false);
    }
    drain(true);
  });
}

// ------------------------------------------------------------------------------------------------
// UV layout pictures

/// Triangle indices sorted by chart (stable), so each chart's triangles are consecutive.
std::vector<std::size_t> by_chart(const UvMesh& mesh) {
  std::vector<std::size_t> order(mesh.triangles.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return mesh.region[a] < mesh.region[b]; });
  return order;
}

std::string hex_color(const std::uint8_t rgb[3]) {
  static const char* digits = "0123456789abcdef";
  std::string s = "#";
  for (int k = 0; k < 3; ++k) {
    s += digits[rgb[k] >> 4];
    s += digits[rgb[k] & 15];
  }
  return s;
}

void darken(const std::uint8_t in[3], std::uint8_t out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = static_cast<std::uint8_t>(in[k] * 6 / 10);
}

void write_svg(const std::string& path, const UvMesh& mesh, const LayoutOptions& options) {
  const double size = options.size;
  std::string buf;
  buf += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(options.size) +
         "\" height=\"" + std::to_string(options.size) + "\" viewBox=\"0 0 " +
         std::to_string(options.size) + " " + std::to_string(options.size) + "\">\n";
  buf +=
      "<title>diskify UV layout: " + std::to_string(mesh.triangles.size()) + " triangles</title>\n";
  buf += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(options.size) + "\" height=\"" +
         std::to_string(options.size) + "\" fill=\"#ffffff\"/>\n";
  const std::vector<std::size_t> order = by_chart(mesh);
  const double stroke = std::max(0.1, size / 4096.0);
  bool open = false;
  int current = 0;
  for (std::size_t t : order) {
    const int r = mesh.region[t];
    if (!open || r != current) {
      if (open) buf += "</g>\n";
      std::uint8_t rgb[3], edge[3];
      region_color(r, rgb);
      darken(rgb, edge);
      buf += "<g id=\"chart" + std::to_string(r) + "\" fill=\"" + hex_color(rgb) + "\"";
      if (options.edges) {
        buf += " stroke=\"" + hex_color(edge) + "\" stroke-width=\"";
        append_fixed(buf, stroke);
        buf += "\" stroke-linejoin=\"round\"";
      }
      buf += ">\n";
      open = true;
      current = r;
    }
    buf += "<polygon points=\"";
    for (int k = 0; k < 3; ++k) {
      const Vec2 q = corner_uv(mesh, mesh.uv_triangles[t][k]);
      if (k) buf += ' ';
      append_fixed(buf, q[0] * size);
      buf += ',';
      append_fixed(buf, (1.0 - q[1]) * size);
    }
    buf += "\"/>\n";
  }
  if (open) buf += "</g>\n";
  buf += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(options.size) + "\" height=\"" +
         std::to_string(options.size) + "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"";
  append_fixed(buf, 2.0 * stroke);
  buf += "\"/>\n</svg>\n";
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  });
}

void write_layout_png(const std::string& path, const UvMesh& mesh, const LayoutOptions& options) {
  const int n = options.size;
  Image image;
  image.width = image.height = n;
  image.rgb.assign(static_cast<std::size_t>(n) * n * 3, 255);
  auto pixel = [&](int x, int y) {  // y from the top row
    return image.rgb.data() + (static_cast<std::size_t>(y) * n + x) * 3;
  };
  // Pixel (x, y) covers u in [x, x + 1) / n, v in [n - 1 - y, n - y) / n.
  auto to_pixels = [&](const Vec2& q) { return Vec2(q[0] * n, (1.0 - q[1]) * n); };
  const std::vector<std::size_t> order = by_chart(mesh);
  for (std::size_t t : order) {
    Vec2 p[3];
    for (int k = 0; k < 3; ++k) p[k] = to_pixels(corner_uv(mesh, mesh.uv_triangles[t][k]));
    const double area =
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    if (area == 0.0) continue;
    const double sign = area > 0 ? 1.0 : -1.0;
    std::uint8_t rgb[3];
    region_color(mesh.region[t], rgb);
    const double x0 = std::min({p[0][0], p[1][0], p[2][0]});
    const double x1 = std::max({p[0][0], p[1][0], p[2][0]});
    const double y0 = std::min({p[0][1], p[1][1], p[2][1]});
    const double y1 = std::max({p[0][1], p[1][1], p[2][1]});
    const int i0 = std::max(0, static_cast<int>(std::floor(x0)));
    const int i1 = std::min(n - 1, static_cast<int>(std::ceil(x1)));
    const int j0 = std::max(0, static_cast<int>(std::floor(y0)));
    const int j1 = std::min(n - 1, static_cast<int>(std::ceil(y1)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double cx = i + 0.5, cy = j + 0.5;
        bool inside = true;
        for (int e = 0; e < 3 && inside; ++e) {
          const Vec2 &a = p[e], &b = p[(e + 1) % 3];
          inside = sign * ((b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0])) >= 0.0;
        }
        if (inside) std::copy(rgb, rgb + 3, pixel(i, j));
      }
  }
  if (options.edges) {
    for (std::size_t t : order) {
      std::uint8_t rgb[3], edge[3];
      region_color(mesh.region[t], rgb);
      darken(rgb, edge);
      for (int k = 0; k < 3; ++k) {
        const Vec2 a = to_pixels(corner_uv(mesh, mesh.uv_triangles[t][k]));
        const Vec2 b = to_pixels(corner_uv(mesh, mesh.uv_triangles[t][(k + 1) % 3]));
        const double len = std::max(std::abs(b[0] - a[0]), std::abs(b[1] - a[1]));
        const int steps = std::max(1, static_cast<int>(std::ceil(len)));
        for (int s = 0; s <= steps; ++s) {
          const double w = static_cast<double>(s) / steps;
          const int x = static_cast<int>(std::floor(a[0] + w * (b[0] - a[0])));
          const int y = static_cast<int>(std::floor(a[1] + w * (b[1] - a[1])));
          if (x >= 0 && y >= 0 && x < n && y < n) std::copy(edge, edge + 3, pixel(x, y));
        }
      }
    }
  }
  for (int i = 0; i < n; ++i)  // the unit square's outline
    for (std::uint8_t* q : {pixel(i, 0), pixel(i, n - 1), pixel(0, i), pixel(n - 1, i)})
      std::fill(q, q + 3, std::uint8_t(0));

  write_png(path, image);
}

}  // namespace

void write_png(const std::string& path, const Image& image) {
  if (image.width < 1 || image.height < 1 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    fail(ErrorCode::invalid_input, path,
         "image of " + std::to_string(image.width) + " x " + std::to_string(image.height) +
             " pixels has " + std::to_string(image.rgb.size()) + " bytes");
  std::string png;
  auto sink = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                               static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &png, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3))
    fail(ErrorCode::io, path, "PNG encoding failed");
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(png.data(), static_cast<std::streamsize>(png.size()));
  });
}

SplitMesh split_at_seams(const UvMesh& mesh) {
  validate("UV mesh", mesh);
  struct Key {
    int point, uv, chart;
    bool operator==(const Key& o) const {
      return point == o.point && uv == o.uv && chart == o.chart;
    }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = std::uint64_t(std::uint32_t(k.point)) * 0x9E3779B97F4A7C15ull;
      h ^= std::uint64_t(std::uint32_t(k.uv)) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
      h ^= std::uint64_t(std::uint32_t(k.chart)) + 0x8CB92BA72F3D8DD7ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  SplitMesh out;
  std::unordered_map<Key, int, KeyHash> id;
  id.reserve(mesh.uvs.size() + mesh.uvs.size() / 4 + 16);
  out.triangles.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const Key key{mesh.triangles[t][k], mesh.uv_triangles[t][k], mesh.region[t]};
      const auto [it, inserted] = id.emplace(key, static_cast<int>(out.point.size()));
      if (inserted) {
        out.point.push_back(key.point);
        out.uv.push_back(corner_uv(mesh, key.uv));
        out.chart.push_back(key.chart);
      }
      tri[k] = it->second;
    }
    out.triangles.push_back(tri);
  }
  return out;
}

void write_gltf(const std::string& path, const UvMesh& mesh, bool binary) {
  validate(path, mesh);
  write_gltf_checked(path, mesh, binary);
}

void write_ply_uv(const std::string& path, const UvMesh& mesh, const PlyOptions& options) {
  validate(path, mesh);
  write_ply_checked(path, mesh, options);
}

void write_uv_layout(const std::string& path, const UvMesh& mesh, const LayoutOptions& options) {
  if (options.size < 16 || options.size > 16384)
    fail(ErrorCode::invalid_option, path,
         "layout size must be in 16..16384 pixels, got " + std::to_string(options.size));
  const std::string ext = lower_extension(path);
  if (ext != ".svg" && ext != ".png")
    fail(ErrorCode::invalid_option, path,
         "unknown layout picture extension '" + ext + "' (expected .svg or .png)");
  validate(path, mesh);
  if (ext == ".svg")
    write_svg(path, mesh, options);
  else
    write_layout_png(path, mesh, options);
}

void write_result(const std::string& path, const UvMesh& mesh) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") {
    write_uv_obj(path, mesh);
  } else if (ext == ".gltf" || ext == ".glb") {
    write_gltf(path, mesh, ext == ".glb");
  } else if (ext == ".ply") {
    write_ply_uv(path, mesh);
  } else {
    fail(ErrorCode::invalid_option, path,
         "unknown output extension '" + ext + "' (expected .obj, .gltf, .glb or .ply)");
  }
}

}  // namespace diskify
