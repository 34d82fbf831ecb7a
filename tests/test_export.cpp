// Tests of export.hpp: seam splitting, glTF / GLB reloaded with tinygltf, PLY reloaded with
// read_soup and parsed for its UV properties, SVG and PNG layout pictures, write_result.

#include <doctest/doctest.h>

#include <stb/stb_image.h>
#include <tiny_gltf.h>
#include <unistd.h>
#include "checks.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/export.hpp"
#include "diskify/io.hpp"
#include "diskify/pack.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/repair.hpp"
#include "diskify/segment.hpp"

namespace fs = std::filesystem;

namespace {

using checks::expect_error;

using diskify::UvMesh;
using diskify::Vec2;
using diskify::Vec3;

class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("diskify-export-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::size_t n_entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path_), {}));
  }

 private:
  fs::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Segmented, Tutte-unwrapped and packed spot as the OBJ writer sees it (several charts).
const UvMesh& spot_uv_mesh() {
  static const UvMesh mesh = [] {
    const diskify::Soup soup = diskify::read_soup(DISKIFY_SOURCE_DIR "/data/spot.obj");
    diskify::RepairResult r = diskify::repair(soup);
    diskify::segment(r.mesh);
    diskify::parameterize_tutte(r.mesh);
    diskify::pack(r.mesh);
    return diskify::make_uv_mesh(soup, r.mesh, r.first_triangle);
  }();
  return mesh;
}

/// Two triangles on a unit square, split by a seam along their shared diagonal's end 2: corner
/// 2 has a different UV index in each triangle; chart 0 and chart 1.
UvMesh two_charts() {
  UvMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.uvs = {{0.1, 0.1}, {0.4, 0.1}, {0.4, 0.4}, {0.6, 0.6}, {0.9, 0.9}, {0.6, 0.9}, {0.9, 0.6}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.uv_triangles = {{0, 1, 2}, {6, 4, 5}};
  m.region = {0, 1};
  return m;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// The accessor's elements as doubles (FLOAT or UNSIGNED_INT components only).
std::vector<double> read_accessor(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& a = model.accessors.at(static_cast<std::size_t>(index));
  const tinygltf::BufferView& view = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
  const tinygltf::Buffer& buffer = model.buffers.at(static_cast<std::size_t>(view.buffer));
  const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const int stride = a.ByteStride(view);
  REQUIRE(stride > 0);
  std::vector<double> out;
  for (std::size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < components; ++c) {
      const std::size_t at = view.byteOffset + a.byteOffset + i * static_cast<std::size_t>(stride) +
                             static_cast<std::size_t>(c) * 4;
      REQUIRE(at + 4 <= buffer.data.size());
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        float x;
        std::memcpy(&x, buffer.data.data() + at, 4);
        out.push_back(x);
      } else {
        REQUIRE(a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
        std::uint32_t x;
        std::memcpy(&x, buffer.data.data() + at, 4);
        out.push_back(x);
      }
    }
  return out;
}

/// Loads a .gltf / .glb with tinygltf and checks it against the UvMesh it was written from.
void check_gltf(const std::string& path, const UvMesh& mesh, bool binary) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  INFO("tinygltf: " << err << " " << warn);
  REQUIRE(ok);
  CHECK(err.empty());
  CHECK(model.asset.version == "2.0");
  REQUIRE(model.meshes.size() == 1);
  REQUIRE(model.meshes[0].primitives.size() == 1);
  REQUIRE(model.scenes.size() == 1);
  CHECK(model.scenes[0].nodes == std::vector<int>{0});
  CHECK(model.nodes.at(0).mesh == 0);
  const tinygltf::Primitive& p = model.meshes[0].primitives[0];
  CHECK(p.mode == TINYGLTF_MODE_TRIANGLES);
  REQUIRE(p.attributes.count("POSITION") == 1);
  REQUIRE(p.attributes.count("TEXCOORD_0") == 1);
  REQUIRE(p.attributes.count("_CHART_ID") == 1);
  CHECK(model.accessors.at(static_cast<std::size_t>(p.indices)).componentType ==
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);

  const std::vector<double> index = read_accessor(model, p.indices);
  const std::vector<double> position = read_accessor(model, p.attributes.at("POSITION"));
  const std::vector<double> texcoord = read_accessor(model, p.attributes.at("TEXCOORD_0"));
  const std::vector<double> chart = read_accessor(model, p.attributes.at("_CHART_ID"));
  const diskify::SplitMesh split = diskify::split_at_seams(mesh);
  const std::size_t nv = split.point.size();
  REQUIRE(index.size() == 3 * mesh.triangles.size());  // same triangle count
  REQUIRE(position.size() == 3 * nv);
  REQUIRE(texcoord.size() == 2 * nv);
  REQUIRE(chart.size() == nv);

  // POSITION's min / max bound the positions.
  const tinygltf::Accessor& pa =
      model.accessors.at(static_cast<std::size_t>(p.attributes.at("POSITION")));
  REQUIRE(pa.minValues.size() == 3);
  REQUIRE(pa.maxValues.size() == 3);
  int wrong_position = 0, wrong_uv = 0, out_of_range = 0, wrong_chart = 0;
  for (std::size_t v = 0; v < nv; ++v)
    for (int d = 0; d < 3; ++d) {
      const double x = position[3 * v + static_cast<std::size_t>(d)];
      if (x < pa.minValues[d] || x > pa.maxValues[d]) ++wrong_position;
    }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::size_t v = static_cast<std::size_t>(index[3 * t + static_cast<std::size_t>(k)]);
      REQUIRE(v < nv);
      const Vec3& p3 = mesh.points[mesh.triangles[t][k]];
      for (int d = 0; d < 3; ++d)
        if (position[3 * v + static_cast<std::size_t>(d)] != static_cast<float>(p3[d]))
          ++wrong_position;
      const Vec2 q = mesh.uvs[mesh.uv_triangles[t][k]];
      const double s = texcoord[2 * v], tt = texcoord[2 * v + 1];
      if (!(s >= 0 && s <= 1 && tt >= 0 && tt <= 1)) ++out_of_range;
      if (s != static_cast<float>(q[0]) || tt != static_cast<float>(1.0 - q[1])) ++wrong_uv;
      if (chart[v] != mesh.region[t]) ++wrong_chart;
    }
  CHECK(wrong_position == 0);
  CHECK(out_of_range == 0);
  CHECK(wrong_uv == 0);
  CHECK(wrong_chart == 0);
}

/// A PLY as written by write_ply_uv, parsed by hand (ascii or binary little-endian).
struct PlyData {
  std::vector<std::string> header;
  std::vector<Vec3> points;
  std::vector<Vec2> vertex_uv;  // per-vertex UVs
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<Vec2, 3>> corner_uv;  // per-corner UVs
  std::vector<int> chart;
};

PlyData parse_ply(const std::string& path) {
  const std::string bytes = slurp(path);
  const std::size_t end = bytes.find("end_header\n");
  REQUIRE(end != std::string::npos);
  PlyData d;
  std::istringstream hs(bytes.substr(0, end));
  std::string line;
  std::size_t nv = 0, nf = 0;
  bool binary = false, per_vertex = false, per_corner = false;
  while (std::getline(hs, line)) {
    d.header.push_back(line);
    std::istringstream ls(line);
    std::string a, b;
    ls >> a >> b;
    if (a == "format") binary = b == "binary_little_endian";
    if (a == "element" && b == "vertex") ls >> nv;
    if (a == "element" && b == "face") ls >> nf;
    if (line == "property float s") per_vertex = true;
    if (line == "property list uchar float texcoord") per_corner = true;
  }
  std::size_t at = end + std::string("end_header\n").size();
  if (binary) {
    auto take = [&](auto& x) {
      REQUIRE(at + sizeof x <= bytes.size());
      std::memcpy(&x, bytes.data() + at, sizeof x);  // the test host is little-endian
      at += sizeof x;
    };
    for (std::size_t v = 0; v < nv; ++v) {
      double x, y, z;
      take(x);
      take(y);
      take(z);
      d.points.emplace_back(x, y, z);
      if (per_vertex) {
        float s, t;
        take(s);
        take(t);
        d.vertex_uv.emplace_back(s, t);
      }
    }
    for (std::size_t f = 0; f < nf; ++f) {
      std::uint8_t n;
      take(n);
      REQUIRE(n == 3);
      std::array<int, 3> tri{};
      for (int& c : tri) {
        std::int32_t x;
        take(x);
        c = x;
      }
      d.faces.push_back(tri);
      if (per_corner) {
        std::uint8_t m;
        take(m);
        REQUIRE(m == 6);
        std::array<Vec2, 3> q;
        for (Vec2& c : q) {
          float u, v;
          take(u);
          take(v);
          c = Vec2(u, v);
        }
        d.corner_uv.push_back(q);
      }
      std::int32_t c;
      take(c);
      d.chart.push_back(c);
    }
    CHECK(at == bytes.size());
  } else {
    std::istringstream body(bytes.substr(at));
    for (std::size_t v = 0; v < nv; ++v) {
      double x, y, z;
      body >> x >> y >> z;
      d.points.emplace_back(x, y, z);
      if (per_vertex) {
        float s, t;
        body >> s >> t;
        d.vertex_uv.emplace_back(s, t);
      }
    }
    for (std::size_t f = 0; f < nf; ++f) {
      int n;
      body >> n;
      REQUIRE(n == 3);
      std::array<int, 3> tri{};
      body >> tri[0] >> tri[1] >> tri[2];
      d.faces.push_back(tri);
      if (per_corner) {
        int m;
        body >> m;
        REQUIRE(m == 6);
        std::array<Vec2, 3> q;
        for (Vec2& c : q) {
          float u, v;
          body >> u >> v;
          c = Vec2(u, v);
        }
        d.corner_uv.push_back(q);
      }
      int c;
      body >> c;
      d.chart.push_back(c);
    }
    REQUIRE(body);
    std::string rest;
    body >> rest;
    CHECK(rest.empty());
  }
  return d;
}

void check_ply(const std::string& path, const UvMesh& mesh, const diskify::PlyOptions& options) {
  const bool per_vertex = options.uv == diskify::PlyUv::per_vertex;
  const diskify::SplitMesh split = diskify::split_at_seams(mesh);
  if (per_vertex) {
    // diskify's own reader: positions (OpenMesh's PLY parser underneath reads them as float)
    // and triangles. OpenMesh 9 cannot parse a face list property other than vertex_indices,
    // so the per-corner file is checked by the parser below only.
    const diskify::Soup soup = diskify::read_soup(path);
    REQUIRE(soup.n_faces() == mesh.triangles.size());
    REQUIRE(soup.n_vertices() == split.point.size());
    int wrong = 0;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      REQUIRE(soup.degree(t) == 3);
      for (int k = 0; k < 3; ++k) {
        const Vec3& a = soup.points[soup.face(t)[k]];
        const Vec3& b = mesh.points[mesh.triangles[t][k]];
        for (int d = 0; d < 3; ++d)
          if (static_cast<float>(a[d]) != static_cast<float>(b[d])) ++wrong;
      }
    }
    CHECK(wrong == 0);
  }

  // The UV and chart properties, parsed by hand.
  const PlyData d = parse_ply(path);
  CHECK(std::count(d.header.begin(), d.header.end(),
                   options.binary ? "format binary_little_endian 1.0" : "format ascii 1.0") == 1);
  CHECK(std::count(d.header.begin(), d.header.end(), "property int chart") == 1);
  REQUIRE(d.faces.size() == mesh.triangles.size());
  REQUIRE(d.chart == mesh.region);
  int wrong_uv = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec2 q = mesh.uvs[mesh.uv_triangles[t][k]];
      const Vec2 expected(static_cast<float>(q[0]), static_cast<float>(q[1]));
      const Vec2 got =
          per_vertex ? d.vertex_uv.at(static_cast<std::size_t>(d.faces[t][k])) : d.corner_uv[t][k];
      if (!(got == expected)) ++wrong_uv;
      if (!(d.points.at(static_cast<std::size_t>(d.faces[t][k])) ==
            mesh.points[mesh.triangles[t][k]]))
        ++wrong_uv;
    }
  CHECK(wrong_uv == 0);
  CHECK((per_vertex ? d.vertex_uv.size() : d.corner_uv.size()) ==
        (per_vertex ? split.point.size() : mesh.triangles.size()));
}

}  // namespace

TEST_CASE("export: split_at_seams") {
  const UvMesh m = two_charts();
  const diskify::SplitMesh s = diskify::split_at_seams(m);
  // Triangle 0 makes vertices 0, 1, 2; triangle 1 shares no (point, uv, chart) with it.
  CHECK(s.point == std::vector<int>{0, 1, 2, 0, 2, 3});
  CHECK(s.chart == std::vector<int>{0, 0, 0, 1, 1, 1});
  CHECK(s.triangles == std::vector<std::array<int, 3>>{{0, 1, 2}, {3, 4, 5}});
  CHECK(s.uv[3] == m.uvs[6]);
  // Without the seam (same UV indices, same chart) the shared corners are shared.
  UvMesh glued = m;
  glued.uv_triangles = {{0, 1, 2}, {0, 2, 3}};
  glued.region = {0, 0};
  CHECK(diskify::split_at_seams(glued).point.size() == 4);
  // The spot atlas: every vertex has one chart, and each triangle's corners carry its chart.
  const UvMesh& spot = spot_uv_mesh();
  const diskify::SplitMesh ss = diskify::split_at_seams(spot);
  CHECK(ss.point.size() >= spot.points.size());
  CHECK(ss.point.size() <= spot.uvs.size());
  for (std::size_t t = 0; t < spot.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = ss.triangles[t][k];
      REQUIRE(ss.chart[v] == spot.region[t]);
      REQUIRE(ss.point[v] == spot.triangles[t][k]);
      REQUIRE(ss.uv[v] == spot.uvs[spot.uv_triangles[t][k]]);
    }
  // Bad indices.
  UvMesh bad = m;
  bad.uv_triangles[1][0] = 7;
  expect_error([&] { diskify::split_at_seams(bad); }, diskify::ErrorCode::invalid_input,
               "UV index");
  bad = m;
  bad.triangles[0][2] = -1;
  expect_error([&] { diskify::split_at_seams(bad); }, diskify::ErrorCode::invalid_input,
               "vertex index");
  bad = m;
  bad.region.pop_back();
  expect_error([&] { diskify::split_at_seams(bad); }, diskify::ErrorCode::invalid_input, "region");
}

TEST_CASE("export: glTF and GLB round trip through tinygltf") {
  TempDir dir;
  for (bool binary : {false, true}) {
    INFO("binary " << binary);
    const std::string path = dir.file(binary ? "spot.glb" : "spot.gltf");
    diskify::write_gltf(path, spot_uv_mesh(), binary);
    const std::string bytes = slurp(path);
    if (binary)
      CHECK(bytes.substr(0, 4) == "glTF");
    else
      CHECK(bytes.find("data:application/octet-stream;base64,") != std::string::npos);
    check_gltf(path, spot_uv_mesh(), binary);
    const UvMesh small = two_charts();
    diskify::write_gltf(path, small, binary);
    check_gltf(path, small, binary);
  }
  CHECK(dir.n_entries() == 2);  // no temporaries left
  UvMesh empty;
  expect_error([&] { diskify::write_gltf(dir.file("empty.glb"), empty, true); },
               diskify::ErrorCode::invalid_input, "no triangles");
  CHECK(!fs::exists(dir.file("empty.glb")));
}

TEST_CASE("export: PLY round trip, per-vertex and per-corner UVs, ascii and binary") {
  TempDir dir;
  for (diskify::PlyUv uv : {diskify::PlyUv::per_vertex, diskify::PlyUv::per_corner})
    for (bool binary : {false, true}) {
      diskify::PlyOptions o;
      o.uv = uv;
      o.binary = binary;
      INFO("per_vertex " << (uv == diskify::PlyUv::per_vertex) << ", binary " << binary);
      const std::string path = dir.file("out.ply");
      diskify::write_ply_uv(path, spot_uv_mesh(), o);
      check_ply(path, spot_uv_mesh(), o);
      diskify::write_ply_uv(path, two_charts(), o);
      check_ply(path, two_charts(), o);
    }
  CHECK(dir.n_entries() == 1);
}

TEST_CASE("export: SVG layout") {
  TempDir dir;
  const UvMesh& mesh = spot_uv_mesh();
  const std::string path = dir.file("layout.svg");
  diskify::write_uv_layout(path, mesh);
  const std::string svg = slurp(path);
  CHECK(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0);
  CHECK(svg.size() > 20);
  CHECK(svg.substr(svg.size() - 7) == "</svg>\n");
  CHECK(count(svg, "<polygon ") == static_cast<int>(mesh.triangles.size()));
  const std::set<int> charts(mesh.region.begin(), mesh.region.end());
  CHECK(count(svg, "<g ") == static_cast<int>(charts.size()));
  CHECK(count(svg, "</g>") == static_cast<int>(charts.size()));
  CHECK(count(svg, "<svg") == 1);
  CHECK(count(svg, "\"/>") == static_cast<int>(mesh.triangles.size()) + 2);  // + two rects
  for (int r : charts) {
    std::uint8_t rgb[3];
    diskify::region_color(r, rgb);
    char hex[8];
    std::snprintf(hex, sizeof hex, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
    INFO("chart " << r);
    CHECK(svg.find("<g id=\"chart" + std::to_string(r) + "\" fill=\"" + hex + "\"") !=
          std::string::npos);
  }
  // Coordinates: the first polygon's first corner is u * 1024, (1 - v) * 1024.
  diskify::LayoutOptions o;
  o.edges = false;
  diskify::write_uv_layout(path, two_charts(), o);
  const std::string small = slurp(path);
  CHECK(small.find("<polygon points=\"102.4,921.6 409.6,921.6 409.6,614.4\"/>") !=
        std::string::npos);
  CHECK(small.find("stroke=\"#") == small.rfind("stroke=\"#"));  // only the outline is stroked
}

TEST_CASE("export: PNG layout") {
  TempDir dir;
  const std::string path = dir.file("layout.png");
  diskify::LayoutOptions o;
  o.size = 200;
  o.edges = false;
  diskify::write_uv_layout(path, two_charts(), o);
  const std::string png = slurp(path);
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()),
                                                static_cast<int>(png.size()), &w, &h, &channels, 3);
  REQUIRE(pixels != nullptr);
  CHECK(w == 200);
  CHECK(h == 200);
  auto at = [&](double u, double v) {  // pixel under UV (u, v)
    const int x = static_cast<int>(u * 200), y = static_cast<int>((1 - v) * 200);
    const unsigned char* p = pixels + (y * 200 + x) * 3;
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  std::uint8_t c0[3], c1[3];
  diskify::region_color(0, c0);
  diskify::region_color(1, c1);
  // Inside triangle 0 (UV (0.1,0.1) (0.4,0.1) (0.4,0.4)) and triangle 1 ((0.9,0.6) (0.9,0.9)
  // (0.6,0.9)), on the white background, on the black outline.
  CHECK(at(0.35, 0.2) == std::array<int, 3>{c0[0], c0[1], c0[2]});
  CHECK(at(0.85, 0.8) == std::array<int, 3>{c1[0], c1[1], c1[2]});
  CHECK(at(0.5, 0.2) == std::array<int, 3>{255, 255, 255});
  CHECK(at(0.0, 0.5) == std::array<int, 3>{0, 0, 0});
  stbi_image_free(pixels);
  // With edges, the spot atlas: every chart's color appears.
  diskify::LayoutOptions e;
  e.size = 1024;
  diskify::write_uv_layout(path, spot_uv_mesh(), e);
  const std::string spot = slurp(path);
  pixels = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(spot.data()),
                                 static_cast<int>(spot.size()), &w, &h, &channels, 3);
  REQUIRE(pixels != nullptr);
  std::set<std::array<int, 3>> colors;
  for (int i = 0; i < w * h; ++i)
    colors.insert({pixels[3 * i], pixels[3 * i + 1], pixels[3 * i + 2]});
  stbi_image_free(pixels);
  for (int r : std::set<int>(spot_uv_mesh().region.begin(), spot_uv_mesh().region.end())) {
    std::uint8_t c[3];
    diskify::region_color(r, c);
    CHECK(colors.count({c[0], c[1], c[2]}) == 1);
  }
  expect_error([&] { diskify::write_uv_layout(dir.file("layout.jpg"), two_charts()); },
               diskify::ErrorCode::invalid_option, ".jpg");
  diskify::LayoutOptions tiny;
  tiny.size = 4;
  expect_error([&] { diskify::write_uv_layout(path, two_charts(), tiny); },
               diskify::ErrorCode::invalid_option, "size");
}

TEST_CASE("export: write_result follows the extension") {
  TempDir dir;
  const UvMesh& mesh = spot_uv_mesh();
  diskify::write_result(dir.file("a.obj"), mesh);
  diskify::write_result(dir.file("a.gltf"), mesh);
  diskify::write_result(dir.file("a.GLB"), mesh);
  diskify::write_result(dir.file("a.ply"), mesh);
  CHECK(slurp(dir.file("a.obj")).rfind("# diskify\nv ", 0) == 0);
  CHECK(slurp(dir.file("a.gltf")).rfind("{", 0) == 0);
  CHECK(slurp(dir.file("a.GLB")).rfind("glTF", 0) == 0);
  CHECK(slurp(dir.file("a.ply")).rfind("ply\nformat ascii 1.0\n", 0) == 0);
  check_gltf(dir.file("a.gltf"), mesh, false);
  check_gltf(dir.file("a.GLB"), mesh, true);
  check_ply(dir.file("a.ply"), mesh, diskify::PlyOptions{});
  CHECK(diskify::read_soup(dir.file("a.obj")).n_faces() == mesh.triangles.size());
  expect_error([&] { diskify::write_result(dir.file("a.stl"), mesh); },
               diskify::ErrorCode::invalid_option, "'.stl'");
  expect_error([&] { diskify::write_result(dir.file("noext"), mesh); },
               diskify::ErrorCode::invalid_option, "extension");
  CHECK(dir.n_entries() == 4);
}
