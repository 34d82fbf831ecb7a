// Tests of read_soup and the writers: every format, every error, round trips.

// OpenMesh's VectorT default constructor leaves its values uninitialised, and GCC 12 at -O2
// may then warn inside OpenMesh::PropertyT<VectorT<double, N>>::push_back (instantiated by
// any use of the mesh), reporting a libstdc++ header line, depending on inlining. A false
// positive (the value is overwritten before use), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"
#include "diskify/repair.hpp"
#include "fixtures.hpp"

namespace {

namespace fs = std::filesystem;
using diskify::ErrorCode;
using diskify::Soup;
using diskify::Vec2;
using diskify::Vec3;

/// A fresh folder under the system temp directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("diskify-io-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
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
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream out(file(name), std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return file(name);
  }
  std::size_t n_entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path_), {}));
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<int>> faces_of(const Soup& s) {
  std::vector<std::vector<int>> out;
  for (std::size_t f = 0; f < s.n_faces(); ++f)
    out.emplace_back(s.face(f), s.face(f) + s.degree(f));
  return out;
}

using Faces = std::vector<std::vector<int>>;

/// read_soup(path) must throw diskify::Error with `code`, naming the file and containing `what`.
void expect_error(const std::string& path, ErrorCode code, const std::string& what) {
  CAPTURE(path);
  CAPTURE(what);
  try {
    diskify::read_soup(path);
    FAIL_CHECK("no exception");
  } catch (const diskify::Error& e) {
    const std::string msg = e.what();
    CAPTURE(msg);
    CHECK(e.code() == code);
    CHECK(msg.find(path) == 0);
    CHECK(msg.find(what) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  }
}

// Little helpers to write binary files.
template <class T>
void put(std::string& out, T value, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

std::string binary_ply(const std::vector<Vec3>& points, const Faces& faces, bool big_endian,
                       bool with_camera, long long declared_vertices = -1,
                       long long declared_faces = -1) {
  std::string h = "ply\nformat ";
  h += big_endian ? "binary_big_endian" : "binary_little_endian";
  h += " 1.0\ncomment test\n";
  if (with_camera) h += "element camera 1\nproperty float view_px\nproperty int viewportx\n";
  h += "element vertex " +
       std::to_string(declared_vertices >= 0 ? declared_vertices : (long long)points.size()) +
       "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n";
  h += "element face " +
       std::to_string(declared_faces >= 0 ? declared_faces : (long long)faces.size()) +
       "\nproperty list uchar int vertex_indices\nend_header\n";
  if (with_camera) {
    put(h, 1.5f, big_endian);
    put(h, std::int32_t(7), big_endian);
  }
  for (const Vec3& p : points) {
    for (int k = 0; k < 3; ++k) put(h, static_cast<float>(p[k]), big_endian);
    put(h, std::uint8_t(200));
  }
  for (const auto& f : faces) {
    put(h, static_cast<std::uint8_t>(f.size()));
    for (int i : f) put(h, std::int32_t(i), big_endian);
  }
  return h;
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& tris) {
  std::string s(80, ' ');
  put(s, static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) put(s, 0.0f);
    for (const Vec3& p : t)
      for (int k = 0; k < 3; ++k) put(s, static_cast<float>(p[k]));
    put(s, std::uint16_t(0));
  }
  return s;
}

std::string ascii_stl(const std::vector<std::array<Vec3, 3>>& tris) {
  std::ostringstream s;
  s.precision(17);
  s << "solid test\n";
  for (const auto& t : tris) {
    s << "  facet normal 0 0 1\n    outer loop\n";
    for (const Vec3& p : t) s << "      vertex " << p[0] << " " << p[1] << " " << p[2] << "\n";
    s << "    endloop\n  endfacet\n";
  }
  s << "endsolid test\n";
  return s.str();
}

std::string ascii_ply(const Soup& soup) {
  std::ostringstream s;
  s.precision(9);
  s << "ply\nformat ascii 1.0\nelement vertex " << soup.n_vertices()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << soup.n_faces()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : soup.points) s << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    s << soup.degree(f);
    for (int k = 0; k < soup.degree(f); ++k) s << " " << soup.face(f)[k];
    s << "\n";
  }
  return s.str();
}

std::string ascii_off(const Soup& soup) {
  std::ostringstream s;
  s.precision(17);
  s << "OFF\n" << soup.n_vertices() << " " << soup.n_faces() << " 0\n";
  for (const Vec3& p : soup.points) s << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    s << soup.degree(f);
    for (int k = 0; k < soup.degree(f); ++k) s << " " << soup.face(f)[k];
    s << "\n";
  }
  return s.str();
}

std::string obj_of(const Soup& soup) {
  std::ostringstream s;
  s.precision(17);
  for (const Vec3& p : soup.points) s << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    s << "f";
    for (int k = 0; k < soup.degree(f); ++k) s << " " << soup.face(f)[k] + 1;
    s << "\n";
  }
  return s.str();
}

float as_float(double x) {
  return static_cast<float>(x);
}

bool valid_soup(const Soup& s) {
  for (int i : s.face_indices)
    if (i < 0 || i >= static_cast<int>(s.n_vertices())) return false;
  for (const Vec3& p : s.points)
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return false;
  return s.n_faces() > 0;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Reading
// ------------------------------------------------------------------------------------------

TEST_CASE("io: OBJ with polygons, negative indices, texcoords and normals") {
  TempDir dir;
  const std::string path =
      dir.write("a.obj",
                "# a comment\n"
                "mtllib nowhere.mtl\n"
                "o thing\n"
                "v 0 0 0\n"
                "v 1 0 0 1.0\n"          // optional w
                "v 1 1 0 0.5 0.5 0.5\n"  // vertex colors
                "v 0 1 0\n"
                "vt 0 0\nvt 1 0\nvn 0 0 1\n"
                "g group\nusemtl none\ns 1\n"
                "f 1/1/1 2/2/1 3/1/1 4/2/1\n"
                "v 0.1 0.2 1e-3\n"
                "  f -1 -4 -3   # relative to the 5 vertices so far\r\n"
                "f 1//1 2//1 \\\n 5//1\n"  // line continuation
                "l 1 2\n"
                "# C:\\models\\\n"  // a comment ending in '\' does not continue
                "v 7 8 9#inline comment\n"
                "f 1 1 2\n"  // repeated index: kept verbatim
                "f 3 4\n");  // too small: kept verbatim
  const Soup s = diskify::read_soup(path);
  REQUIRE(s.n_vertices() == 6);
  CHECK(s.points[2] == Vec3(1, 1, 0));
  CHECK(s.points[5] == Vec3(7, 8, 9));
  CHECK(s.points[4] == Vec3(0.1, 0.2, 1e-3));  // double precision, bit-exact
  CHECK(faces_of(s) == Faces{{0, 1, 2, 3}, {4, 1, 2}, {0, 1, 4}, {0, 0, 1}, {2, 3}});
}

TEST_CASE("io: OFF variants") {
  TempDir dir;
  const Soup a = diskify::read_soup(dir.write("a.off",
                                              "OFF\n# comment\n\n4 3 0\n"
                                              "0 0 0\n1 0 0   # trailing comment\n"
                                              "0.5 1 0\n0.5 0.5 1\n"
                                              "3 0 1 2\n4 0 1 3 2 255 0 0\n3 1 1 3\n"));
  CHECK(a.n_vertices() == 4);
  CHECK(a.points[2] == Vec3(0.5, 1, 0));
  CHECK(faces_of(a) == Faces{{0, 1, 2}, {0, 1, 3, 2}, {1, 1, 3}});
  const Soup b = diskify::read_soup(dir.write(
      "b.OFF", "COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n"));
  CHECK(b.n_vertices() == 3);
  CHECK(b.points[1] == Vec3(1, 0, 0));
  CHECK(faces_of(b) == Faces{{0, 1, 2}});
  const Soup c = diskify::read_soup(dir.write(
      "c.off", "NOFF\r\n3 1 0\r\n0 0 0 0 0 1\r\n1e0 0 0 0 0 1\r\n0 1 0 0 0 1\r\n3 2 1 0\r\n"));
  CHECK(c.points[1] == Vec3(1, 0, 0));
  CHECK(faces_of(c) == Faces{{2, 1, 0}});
  const Soup d = diskify::read_soup(
      dir.write("d.off", "OFF3 1 0\n0 0 0\n+1 0 0#c\n0 1 0\n3 0 1 2\n"));  // ModelNet style
  CHECK(d.points[1] == Vec3(1, 0, 0));
  CHECK(faces_of(d) == Faces{{0, 1, 2}});
}

TEST_CASE("io: ascii PLY") {
  TempDir dir;
  const std::string path = dir.write("a.ply",
                                     "ply\nformat ascii 1.0\ncomment hello\n"
                                     "element vertex 4\nproperty double x\nproperty double y\n"
                                     "property double z\nproperty uchar red\n"
                                     "element face 3\nproperty list uchar int vertex_indices\n"
                                     "end_header\n"
                                     "0 0 0 1\n1 0 0 2\n0.25 0.5 0 3\n0.1 0 2 4\n"
                                     "3 0 1 2\n4 0 1 3 2\n3 2 2 1\n");
  const Soup s = diskify::read_soup(path);
  REQUIRE(s.n_vertices() == 4);
  CHECK(s.points[2] == Vec3(0.25, 0.5, 0));
  // `double` properties are read exactly (and `float` ones as float: see below).
  CHECK(s.points[3][0] == 0.1);
  CHECK(faces_of(s) == Faces{{0, 1, 2}, {0, 1, 3, 2}, {2, 2, 1}});
}

TEST_CASE("io: binary PLY, both endiannesses, with an extra element") {
  TempDir dir;
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, 0.25, -1}};
  const Faces faces = {{0, 1, 2}, {0, 3, 1}, {1, 3, 2, 0}, {0, 0, 1}};
  for (bool big : {false, true}) {
    for (bool camera : {false, true}) {
      CAPTURE(big);
      CAPTURE(camera);
      const Soup s = diskify::read_soup(dir.write("b.ply", binary_ply(pts, faces, big, camera)));
      CHECK(s.points == pts);
      CHECK(faces_of(s) == faces);
    }
  }
}

TEST_CASE("io: PLY layouts OpenMesh's reader misread: each property read as declared") {
  TempDir dir;
  // Face properties before and after the index list (a scalar and a list OpenMesh does not
  // know), a list in an element before the vertices, an obj_info line that holds header words,
  // integer and double coordinates, and an element of no properties declared 2^64 - 1 times.
  const std::string head =
      "comment x\nobj_info element face 9 property list uchar int vertex_indices\n"
      "element nothing 18446744073709551615\n"
      "element edge 2\nproperty list uchar int vertex_pair\nproperty uchar flag\n"
      "element vertex 4\nproperty short x\nproperty double y\nproperty float z\n"
      "element face 2\nproperty ushort flags\nproperty list uchar uint vertex_indices\n"
      "property list int float texcoord\nend_header\n";
  const std::vector<Vec3> points = {{0, 0, 0}, {1, 0, 0.5}, {0, 0.1, 0}, {-2, 1, -0.25}};
  const Faces faces = {{0, 1, 2}, {3, 2, 1, 0}};
  const std::string ascii = "ply\nformat ascii 1.0\n" + head +
                            "2 0 1 7\n2 1 2 8\n"
                            "0 0 0\n1 0 0.5\n0 0.1 0\n-2 1 -0.25\n"
                            "5 3 0 1 2 2 0.5 0.5\n6 4 3 2 1 0 0\n";
  for (bool big : {false, true}) {
    CAPTURE(big);
    std::string bin = std::string("ply\nformat ") +
                      (big ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" + head;
    for (int e = 0; e < 2; ++e) {
      put(bin, std::uint8_t(2));
      put(bin, std::int32_t(e), big);
      put(bin, std::int32_t(e + 1), big);
      put(bin, std::uint8_t(7 + e));
    }
    for (const Vec3& p : points) {
      put(bin, static_cast<std::int16_t>(p[0]), big);
      put(bin, p[1], big);
      put(bin, static_cast<float>(p[2]), big);
    }
    for (std::size_t f = 0; f < faces.size(); ++f) {
      put(bin, std::uint16_t(5 + f), big);
      put(bin, static_cast<std::uint8_t>(faces[f].size()));
      for (int i : faces[f]) put(bin, static_cast<std::uint32_t>(i), big);
      put(bin, std::int32_t(f == 0 ? 2 : 0), big);
      if (f == 0) {
        put(bin, 0.5f, big);
        put(bin, 0.5f, big);
      }
    }
    const Soup b = diskify::read_soup(dir.write("layout.ply", bin));
    CHECK(b.points == points);
    CHECK(faces_of(b) == faces);
  }
  const Soup a = diskify::read_soup(dir.write("layout-ascii.ply", ascii));
  CHECK(a.points == points);
  CHECK(faces_of(a) == faces);
  // What the reader refuses, with the line.
  const std::string v3 = "property float x\nproperty float y\nproperty float z\n";
  expect_error(dir.write("type.ply",
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\n"
                         "end_header\n"),
               ErrorCode::parse, "line 4: unknown PLY type 'half'");
  expect_error(dir.write("count.ply",
                         "ply\nformat ascii 1.0\nelement face 1\nproperty list "
                         "float int vertex_indices\nend_header\n"),
               ErrorCode::parse, "line 4: a PLY list count of type 'float'");
  expect_error(dir.write("twice.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + v3 +
                                          "element vertex 1\n" + v3 + "end_header\n"),
               ErrorCode::parse, "line 7: a second PLY element 'vertex'");
  expect_error(dir.write("findex.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + v3 +
                                           "element face 1\nproperty list uchar float "
                                           "vertex_indices\nend_header\n"),
               ErrorCode::parse, "PLY face list 'vertex_indices' does not hold integers");
  expect_error(dir.write("fcount.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + v3 +
                                           "element face 1\nproperty list uchar int "
                                           "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                                           "3.5 0 1 2\n"),
               ErrorCode::parse, "line 13: '3.5' is not an integer");
  expect_error(dir.write("index.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + v3 +
                                          "element face 1\nproperty list uchar int "
                                          "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                                          "3 0 1 4294967296\n"),
               ErrorCode::invalid_input,
               "face 0 references vertex 4294967296 but the file has only 3");
  // A `float` coordinate beyond float's range is no number a float holds.
  expect_error(dir.write("big.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + v3 +
                                        "element face 1\nproperty list uchar int "
                                        "vertex_indices\nend_header\n0 0 0\n1e39 0 0\n0 1 0\n"
                                        "3 0 1 2\n"),
               ErrorCode::invalid_input, "vertex 1 (line 11) has a non-finite coordinate");
}

TEST_CASE("io: STL ascii and binary, welded by exact coordinate") {
  TempDir dir;
  const std::vector<std::array<Vec3, 3>> tris = {
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
      {Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)},
      {Vec3(-0.0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)},  // -0 welds with 0
      {Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(1, 1, 0)}};    // degenerate: kept
  const Faces expected = {{0, 1, 2}, {1, 3, 2}, {0, 2, 4}, {4, 4, 3}};
  const Soup a = diskify::read_soup(dir.write("a.stl", ascii_stl(tris)));
  CHECK(a.n_vertices() == 5);
  CHECK(faces_of(a) == expected);
  const Soup b = diskify::read_soup(dir.write("b.STL", binary_stl(tris)));
  CHECK(b.n_vertices() == 5);
  CHECK(faces_of(b) == expected);
  CHECK(b.points == a.points);
  // A binary STL whose header starts with "solid" is still binary.
  std::string bin = binary_stl(tris);
  bin.replace(0, 5, "solid");
  CHECK(faces_of(diskify::read_soup(dir.write("c.stl", bin))) == expected);
  // A non-ASCII solid name.
  const Soup u =
      diskify::read_soup(dir.write("u.stl", "solid Teil_\xc3\xa4\n" + ascii_stl(tris).substr(11)));
  CHECK(faces_of(u) == expected);
  // Several solids in one ascii file.
  const Soup d =
      diskify::read_soup(dir.write("d.stl", ascii_stl({tris[0]}) + ascii_stl({tris[1]})));
  CHECK(faces_of(d) == Faces{{0, 1, 2}, {1, 3, 2}});
}

TEST_CASE("io: read_soup_from_memory reads what read_soup reads from a file") {
  TempDir dir;
  const Soup ref = fixtures::icosphere(1);
  const std::string ply = ascii_ply(ref), obj = obj_of(ref);
  const Soup from_file = diskify::read_soup(dir.write("m.ply", ply));
  const Soup from_memory = diskify::read_soup_from_memory(ply, ".PLY", "m.ply");
  CHECK(from_memory.points == from_file.points);
  CHECK(faces_of(from_memory) == faces_of(from_file));
  CHECK(faces_of(diskify::read_soup_from_memory(obj, "obj")) == faces_of(ref));
  CHECK(diskify::read_uv_obj_from_memory(obj).triangles.size() == ref.n_faces());
  // Errors name what the caller called it.
  try {
    diskify::read_soup_from_memory(ply.substr(0, 200), "ply", "upload #3");
    FAIL("read");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == ErrorCode::parse);
    CHECK(std::string(e.what()).rfind("upload #3: ", 0) == 0);
  }
  try {
    diskify::read_soup_from_memory(ply, "xyz", "cloud");
    FAIL("read");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == ErrorCode::invalid_option);
    CHECK(std::string(e.what()) ==
          "cloud: unsupported format 'xyz' (expected obj, off, ply or stl)");
  }
}

TEST_CASE("io: every format reads the same soup") {
  TempDir dir;
  const Soup ref = fixtures::icosphere(1);  // 42 vertices, 80 triangles
  const Soup obj = diskify::read_soup(dir.write("x.obj", obj_of(ref)));
  const Soup off = diskify::read_soup(dir.write("x.off", ascii_off(ref)));
  const Soup ply = diskify::read_soup(dir.write("x.ply", ascii_ply(ref)));
  CHECK(obj.points == ref.points);  // printed with 17 digits, read back exactly
  CHECK(off.points == ref.points);
  CHECK(faces_of(obj) == faces_of(ref));
  CHECK(faces_of(off) == faces_of(ref));
  CHECK(faces_of(ply) == faces_of(ref));
  bool float_close = true;
  for (std::size_t i = 0; i < ref.n_vertices(); ++i)
    for (int k = 0; k < 3; ++k)
      float_close =
          float_close && ply.points[i][k] == static_cast<double>(as_float(ref.points[i][k]));
  CHECK(float_close);
}

TEST_CASE("io: file errors") {
  TempDir dir;
  expect_error(dir.file("missing.obj"), ErrorCode::io, "no such file");
  expect_error(dir.write("empty.obj", ""), ErrorCode::parse, "empty");
  fs::create_directories(dir.file("folder.obj"));
  expect_error(dir.file("folder.obj"), ErrorCode::io, "directory");
  const std::string xyz = dir.write("points.xyz", "0 0 0\n");
  try {
    diskify::read_soup(xyz);
    FAIL_CHECK("no exception");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == ErrorCode::io);
    CHECK(std::string(e.what()) ==
          xyz + ": unsupported format '.xyz' (expected .obj, .off, .ply or .stl)");
  }
  expect_error(dir.write("noext", "v 0 0 0\n"), ErrorCode::io, "unsupported format ''");
}

TEST_CASE("io: content errors name the file and the cause") {
  TempDir dir;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  // Non-finite coordinates.
  expect_error(dir.write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
               ErrorCode::invalid_input, "vertex 1 (line 2) has a non-finite coordinate");
  expect_error(dir.write("inf.obj", tri + "v 1e999 0 0\nf 1 2 3\n"), ErrorCode::invalid_input,
               "vertex 3 (line 4) has a non-finite coordinate");
  expect_error(dir.write("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n"),
               ErrorCode::invalid_input, "vertex 2 (line 5) has a non-finite coordinate");
  expect_error(dir.write("nan.ply",
                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
                         "float y\nproperty float z\nelement face 1\nproperty list uchar int "
                         "vertex_indices\nend_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
               ErrorCode::invalid_input, "vertex 1 (line 11) has a non-finite coordinate");
  expect_error(dir.write("nanb.ply", binary_ply({{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}}, {{0, 1, 2}},
                                                false, false)),
               ErrorCode::invalid_input, "vertex 2 has a non-finite coordinate");
  expect_error(dir.write("nan.stl",
                         "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\n"
                         "vertex 1 0 0\nvertex 0 nan 0\nendloop\nendfacet\nendsolid\n"),
               ErrorCode::invalid_input, "facet 0 (line 6) has a vertex with a non-finite");
  // Indices.
  expect_error(dir.write("range.obj", tri + "f 1 2 999\n"), ErrorCode::invalid_input,
               "face 0 (line 4) references vertex 999 but the file has only 3 vertices");
  // The largest index that fits an int (fuzz_obj: its message overflowed).
  expect_error(dir.write("max.obj", tri + "f 1 2 2147483648\n"), ErrorCode::invalid_input,
               "references vertex 2147483648 but the file has only 3 vertices");
  expect_error(dir.write("zero.obj", tri + "f 0 1 2\n"), ErrorCode::invalid_input,
               "vertex index 0");
  expect_error(dir.write("rel.obj", tri + "f -1 -2 -4\n"), ErrorCode::invalid_input,
               "relative index -4");
  expect_error(dir.write("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"),
               ErrorCode::invalid_input, "references vertex 9");
  expect_error(dir.write("neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
               ErrorCode::invalid_input, "references vertex -1");
  expect_error(dir.write("range.ply",
                         binary_ply({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}}, false, false)),
               ErrorCode::invalid_input, "face 0 references vertex 3 but the file has only 3");
  expect_error(dir.write("neg.ply",
                         binary_ply({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, -1, 2}}, true, false)),
               ErrorCode::invalid_input, "negative vertex index -1");
  // No faces.
  expect_error(dir.write("cloud.obj", tri), ErrorCode::invalid_input, "no faces");
  expect_error(dir.write("cloud.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
               ErrorCode::invalid_input, "no faces");
  expect_error(dir.write("cloud.ply", binary_ply({{0, 0, 0}}, {}, false, false)),
               ErrorCode::invalid_input, "no faces");
  // Malformed.
  expect_error(dir.write("short.obj", "v 0 0\nv 1 0 0\n"), ErrorCode::parse,
               "line 1: malformed vertex");
  expect_error(dir.write("junk.obj", tri + "f 1 2 x\n"), ErrorCode::parse,
               "line 4: malformed face corner 'x'");
  expect_error(dir.write("junk.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 two\n"),
               ErrorCode::parse, "malformed vertex index");
  expect_error(dir.write("junk.ply",
                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
                         "float y\nproperty float z\nelement face 1\nproperty list uchar int "
                         "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 one 2\n"),
               ErrorCode::parse, "'one' is not a finite number");
  expect_error(dir.write("magic.ply", "plx\n"), ErrorCode::parse, "not a PLY file");
  const std::string ply_head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n";
  const std::string ply_body = "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_error(dir.write("noz.ply", ply_head +
                                        "property float w\nelement face 1\nproperty list "
                                        "uchar int vertex_indices\n" +
                                        ply_body),
               ErrorCode::parse, "no x, y and z");
  expect_error(dir.write("nolist.ply", ply_head +
                                           "property float z\nelement face 1\nproperty list "
                                           "uchar int corners\n" +
                                           ply_body),
               ErrorCode::parse, "no 'vertex_indices' list");
  CHECK(faces_of(diskify::read_soup(
            dir.write("alias.ply", ply_head +
                                       "property float z\nelement face 1\nproperty list "
                                       "uint8 int32 vertex_index\n" +
                                       ply_body))) == Faces{{0, 1, 2}});
  expect_error(dir.write("magic.off", "OF\n3 1 0\n"), ErrorCode::parse, "not an OFF file");
  expect_error(dir.write("bin.off", "OFF BINARY\n"), ErrorCode::parse, "binary OFF");
  expect_error(dir.write("tiny.stl", "hello"), ErrorCode::parse, "not an STL file");
}

TEST_CASE("io: truncated files") {
  TempDir dir;
  expect_error(dir.write("t.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), ErrorCode::parse,
               "truncated OFF file: header declares 3 vertices and 2 faces, found 3 vertices and "
               "1 faces");
  expect_error(dir.write("t2.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n"), ErrorCode::parse,
               "truncated OFF");
  expect_error(dir.write("t3.off", "OFF\n"), ErrorCode::parse, "no vertex and face counts");
  // Huge declared counts: an error, quickly, without allocating for them.
  expect_error(dir.write("huge.off", "OFF\n2000000000 2000000000 0\n0 0 0\n"), ErrorCode::parse,
               "truncated OFF");
  expect_error(dir.write("t.ply",
                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
                         "float y\nproperty float z\nelement face 5\nproperty list uchar int "
                         "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n"),
               ErrorCode::parse,
               "truncated PLY file: header declares 3 vertices and 5 faces, read 3 vertices and");
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  // Binary bodies are walked before OpenMesh reads them (it would go on past the end with values
  // it never read): the message names the element and record where the file ends.
  expect_error(dir.write("tb.ply", binary_ply(pts, {{0, 1, 2}}, false, false, 3, 4)),
               ErrorCode::parse,
               "cannot parse PLY file (truncated or malformed): the binary body ends in element "
               "'face' 1 of 4");
  expect_error(dir.write("hugeb.ply", binary_ply(pts, {{0, 1, 2}}, false, false, 2000000000, 1)),
               ErrorCode::parse,
               "cannot parse PLY file (truncated or malformed): the binary body ends in element "
               "'vertex' 4 of 2000000000");
  const std::string two = binary_ply(pts, {{0, 1, 2}, {0, 2, 1}}, true, true);
  expect_error(dir.write("cutb.ply", two.substr(0, two.size() - 2)), ErrorCode::parse,
               "the binary body ends in element 'face' 1 of 2");
  expect_error(dir.write("cutv.ply", two.substr(0, two.size() - 40)), ErrorCode::parse,
               "the binary body ends in element 'vertex' 1 of 3");
  expect_error(dir.write("nohead.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"),
               ErrorCode::parse, "no 'end_header'");
  const std::string stl = binary_stl({{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
                                      {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}});
  expect_error(dir.write("t.stl", stl.substr(0, stl.size() - 10)), ErrorCode::parse,
               "truncated or malformed binary STL");
  const std::string astl = ascii_stl({{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}});
  expect_error(dir.write("ta.stl", astl.substr(0, astl.size() - 10)), ErrorCode::parse,
               "truncated or malformed ASCII STL");
}

TEST_CASE("io: files cut anywhere give an error or a valid prefix, never a crash") {
  TempDir dir;
  const Soup ref = fixtures::torus(12, 6);
  std::vector<std::array<Vec3, 3>> tris;
  for (std::size_t f = 0; f < ref.n_faces(); ++f)
    tris.push_back(
        {ref.points[ref.face(f)[0]], ref.points[ref.face(f)[1]], ref.points[ref.face(f)[2]]});
  std::vector<Vec3> pts = ref.points;
  const std::map<std::string, std::string> files = {
      {"c.obj", obj_of(ref)},     {"c.off", ascii_off(ref)},
      {"c.ply", ascii_ply(ref)},  {"cb.ply", binary_ply(pts, faces_of(ref), false, true)},
      {"c.stl", ascii_stl(tris)}, {"cb.stl", binary_stl(tris)}};
  for (const auto& [name, bytes] : files) {
    CAPTURE(name);
    int errors = 0, prefixes = 0;
    for (int i = 1; i < 40; ++i) {
      const std::size_t cut = bytes.size() * i / 40;
      const std::string path = dir.write(name, bytes.substr(0, cut));
      try {
        const Soup s = diskify::read_soup(path);
        CHECK(valid_soup(s));
        CHECK(s.n_faces() <= ref.n_faces());
        ++prefixes;
      } catch (const diskify::Error& e) {
        CHECK(std::string(e.what()).find(path) == 0);
        ++errors;
      }
    }
    // Only OBJ has no declared counts: a cut OBJ can be a shorter valid file.
    if (name != "c.obj") CHECK(prefixes == 0);
    if (name != "c.obj") CHECK(errors == 39);
  }
}

TEST_CASE("io: shared meshes cut in half") {
  const char* dir_env = std::getenv("DISKIFY_SHARED_MESHES");
  if (!dir_env || !*dir_env) {
    MESSAGE("DISKIFY_SHARED_MESHES is not set: skipping the shared truncation test");
    return;
  }
  TempDir dir;
  for (const std::string name : {"fertility.off", "turbineblade.ply", "rangemap_lato000.ply",
                                 "spot.obj", "beast_quads.obj", "tray_bottom.stl"}) {
    CAPTURE(name);
    const std::string bytes = slurp(std::string(dir_env) + "/" + name);
    REQUIRE(!bytes.empty());
    const std::string path = dir.write(name, bytes.substr(0, bytes.size() / 2));
    const bool obj = name.size() > 4 && name.substr(name.size() - 4) == ".obj";
    try {
      const Soup s = diskify::read_soup(path);
      CHECK_MESSAGE(obj, "a truncated file with declared counts was accepted");
      CHECK(valid_soup(s));
    } catch (const diskify::Error& e) {
      CHECK(std::string(e.what()).find(path) == 0);
    }
  }
}

// ------------------------------------------------------------------------------------------
// Writing
// ------------------------------------------------------------------------------------------

namespace {

/// A soup with a quad, triangles, a skipped (repeated-index) face and a too-small face, with
/// coordinates that need all 17 digits.
Soup writer_soup() {
  Soup s;
  s.points = {{0, 0, 0},       {1.0 / 3, 0, 0}, {1.0 / 3, 0.1, 0}, {0, 0.1, 1e-300},
              {0.7, 0.05, -2}, {5, 5, 5},       {-0.0, 1e20, 3}};
  s.add_face({0, 1, 2, 3});  // quad: 2 triangles
  s.add_face({1, 4, 2});
  s.add_face({2, 2, 4});  // skipped: 1 triangle on vts of a chart
  s.add_face({0, 1});     // skipped, too small: no triangle
  s.add_face({0, 3, 5});
  return s;
}

struct ParsedObj {
  std::vector<Vec3> v;
  std::vector<Vec2> vt;
  std::vector<std::vector<std::pair<int, int>>> f;  // (v, vt), 0-based
  bool header = false;
};

ParsedObj parse_obj(const std::string& text) {
  ParsedObj out;
  std::istringstream in(text);
  std::string line;
  auto num = [](const std::string& tok) {
    double d = std::numeric_limits<double>::quiet_NaN();
    auto r = std::from_chars(tok.data(), tok.data() + tok.size(), d);
    REQUIRE(r.ec == std::errc());
    REQUIRE(r.ptr == tok.data() + tok.size());
    return d;
  };
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string kw, a, b, c;
    ls >> kw;
    if (kw == "#") {
      ls >> a;
      out.header = out.header || a == "diskify";
    } else if (kw == "v") {
      ls >> a >> b >> c;
      out.v.emplace_back(num(a), num(b), num(c));
    } else if (kw == "vt") {
      ls >> a >> b;
      REQUIRE(!ls.fail());
      std::string extra;
      CHECK(!(ls >> extra));
      out.vt.emplace_back(num(a), num(b));
    } else if (kw == "f") {
      std::vector<std::pair<int, int>> corners;
      std::string tok;
      while (ls >> tok) {
        const auto slash = tok.find('/');
        REQUIRE(slash != std::string::npos);
        corners.emplace_back(std::stoi(tok.substr(0, slash)) - 1,
                             std::stoi(tok.substr(slash + 1)) - 1);
      }
      out.f.push_back(corners);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("io: write_uv_obj round trip") {
  TempDir dir;
  const Soup soup = writer_soup();
  diskify::RepairResult r = diskify::repair(soup);
  REQUIRE(r.mesh.n_faces() == 4);
  diskify::Mesh& mesh = r.mesh;
  auto uv = diskify::halfedge_uv(mesh);
  auto region = diskify::face_region(mesh);
  // A UV per corner that differs between the faces around a vertex, so vt dedupe is exercised:
  // faces 0 and 1 share their UVs, faces 2 and 3 are offset.
  for (auto fh : mesh.faces()) {
    region[fh] = fh.idx() / 2;
    for (auto h : mesh.fh_range(fh)) {
      const Vec3 p = mesh.point(mesh.to_vertex_handle(h));
      uv[h] = Vec2(p[0] + 0.1 * (fh.idx() / 2), p[1] / 3);
    }
  }
  // Face 3's three vertices all get the same UV: still three vts (dedupe is per mesh vertex).
  for (auto h : mesh.fh_range(OpenMesh::FaceHandle(3))) uv[h] = Vec2(0.25, 0.75);
  const std::string path = dir.file("out.obj");
  diskify::write_uv_obj(path, soup, mesh, r.first_triangle);
  const std::string text = slurp(path);
  CHECK(text.rfind("# diskify\n", 0) == 0);
  const ParsedObj obj = parse_obj(text);
  CHECK(obj.header);
  CHECK(obj.v == soup.points);  // bit-exact

  // Faces: the fan triangles of every face with >= 3 corners, in order, with input indices.
  const Faces expected = {{0, 1, 2}, {0, 2, 3}, {1, 4, 2}, {2, 2, 4}, {0, 3, 5}};
  REQUIRE(obj.f.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    REQUIRE(obj.f[i].size() == 3);
    for (int k = 0; k < 3; ++k) CHECK(obj.f[i][k].first == expected[i][k]);
  }
  // The skipped face (2, 2, 4) has no vt of its own: its corners take the vts of vertices 2 and
  // 4 in the chart that holds both, mesh face 2 = line 2 (1, 4, 2) (faces 0 and 1 form the
  // other chart, which holds only vertex 2; faces 2 and 3 share no UV edge).
  CHECK(obj.f[3][0].second == obj.f[2][2].second);
  CHECK(obj.f[3][1].second == obj.f[2][2].second);
  CHECK(obj.f[3][2].second == obj.f[2][1].second);
  const int n_vt = static_cast<int>(obj.vt.size());
  // Every other corner's vt is the halfedge_uv of its mesh corner; vts are numbered in order of
  // first use and deduplicated per (mesh vertex, UV).
  const int mesh_face_of_line[] = {0, 1, 2, -1, 3};
  auto vorigin = diskify::vertex_origin(mesh);
  int next_new = 0;
  std::map<std::pair<int, std::pair<double, double>>, int> seen;
  for (std::size_t i = 0; i < obj.f.size(); ++i) {
    if (mesh_face_of_line[i] < 0) continue;
    const auto fh = OpenMesh::FaceHandle(mesh_face_of_line[i]);
    for (int k = 0; k < 3; ++k) {
      const auto [vi, ti] = obj.f[i][k];
      REQUIRE(ti >= 0);
      REQUIRE(ti < n_vt);
      OpenMesh::HalfedgeHandle corner;
      for (auto h : mesh.fh_range(fh))
        if (vorigin[mesh.to_vertex_handle(h)] == vi) corner = h;
      REQUIRE(corner.is_valid());
      CHECK(obj.vt[ti] == uv[corner]);
      const auto key = std::make_pair(mesh.to_vertex_handle(corner).idx(),
                                      std::make_pair(uv[corner][0], uv[corner][1]));
      auto it = seen.find(key);
      if (it == seen.end()) {
        CHECK(ti == next_new);
        seen[key] = ti;
        ++next_new;
      } else {
        CHECK(ti == it->second);
      }
    }
  }
  CHECK(next_new == n_vt);

  // Re-read with read_soup: same points (bit-exact) and the triangles.
  const Soup back = diskify::read_soup(path);
  CHECK(back.points == soup.points);
  CHECK(faces_of(back) == expected);

  // Deterministic: byte-identical when written again.
  diskify::write_uv_obj(dir.file("again.obj"), soup, mesh, r.first_triangle);
  CHECK(slurp(dir.file("again.obj")) == text);

  // Region ids: one per f line, -1 for the skipped face (the UvMesh gives it its chart's).
  CHECK(diskify::make_uv_mesh(soup, mesh, r.first_triangle).region ==
        std::vector<int>{0, 0, 1, 1, 1});
  diskify::write_region_ids(dir.file("regions.txt"), soup, mesh, r.first_triangle);
  CHECK(slurp(dir.file("regions.txt")) == "0\n0\n1\n-1\n1\n");

  // Region PLY: the input vertices and the same triangles, with colors and region ids.
  const std::string ply = dir.file("regions.ply");
  diskify::write_region_ply(ply, soup, mesh, r.first_triangle);
  const Soup pback = diskify::read_soup(ply);
  CHECK(pback.n_vertices() == soup.n_vertices());
  CHECK(faces_of(pback) == expected);
  const std::string ptext = slurp(ply);
  CHECK(ptext.find("property int region\n") != std::string::npos);
  std::istringstream in(ptext.substr(ptext.find("end_header\n") + 11));
  for (std::size_t i = 0; i < soup.n_vertices(); ++i) {
    std::string l;
    std::getline(in, l);
  }
  const int regions[] = {0, 0, 1, -1, 1};
  for (int rid : regions) {
    int n, a, b, c, red, green, blue, reg;
    in >> n >> a >> b >> c >> red >> green >> blue >> reg;
    REQUIRE(in);
    std::uint8_t rgb[3];
    diskify::region_color(rid, rgb);
    CHECK(reg == rid);
    CHECK(red == rgb[0]);
    CHECK(green == rgb[1]);
    CHECK(blue == rgb[2]);
  }
}

TEST_CASE("io: write_uv_obj rejects a mismatched first_triangle") {
  TempDir dir;
  const Soup soup = fixtures::tetrahedron();
  diskify::RepairResult r = diskify::repair(soup);
  std::vector<int> wrong = r.first_triangle;
  wrong.pop_back();
  CHECK_THROWS_AS(diskify::write_uv_obj(dir.file("x.obj"), soup, r.mesh, wrong), diskify::Error);
  wrong = r.first_triangle;
  std::swap(wrong[0], wrong[1]);  // face_origin no longer matches
  CHECK_THROWS_AS(diskify::write_uv_obj(dir.file("x.obj"), soup, r.mesh, wrong), diskify::Error);
  CHECK(dir.n_entries() == 0);
}

TEST_CASE("io: region_color") {
  std::uint8_t gray[3];
  diskify::region_color(-1, gray);
  CHECK((gray[0] == 128 && gray[1] == 128 && gray[2] == 128));
  std::vector<std::array<int, 3>> colors;
  for (int r = 0; r < 32; ++r) {
    std::uint8_t c[3], again[3];
    diskify::region_color(r, c);
    diskify::region_color(r, again);
    CHECK(std::memcmp(c, again, 3) == 0);
    colors.push_back({c[0], c[1], c[2]});
  }
  for (std::size_t i = 0; i < colors.size(); ++i)
    for (std::size_t j = i + 1; j < colors.size(); ++j) {
      const int d = std::abs(colors[i][0] - colors[j][0]) + std::abs(colors[i][1] - colors[j][1]) +
                    std::abs(colors[i][2] - colors[j][2]);
      CHECK(d >= 12);
    }
}

TEST_CASE("io: write_file_atomically") {
  TempDir dir;
  const std::string target = dir.file("out.txt");
  diskify::write_file_atomically(target, [](std::ostream& out) { out << "first\n"; });
  CHECK(slurp(target) == "first\n");
  CHECK(dir.n_entries() == 1);
  diskify::write_file_atomically(target, [](std::ostream& out) { out << "second\n"; });
  CHECK(slurp(target) == "second\n");
  CHECK(dir.n_entries() == 1);

  // A throwing callback: the exception propagates, the old file stays, no temporary remains.
  struct Boom {};
  CHECK_THROWS_AS(diskify::write_file_atomically(target,
                                                 [](std::ostream& out) {
                                                   out << "partial";
                                                   throw Boom{};
                                                 }),
                  Boom);
  CHECK(slurp(target) == "second\n");
  CHECK(dir.n_entries() == 1);
  const std::string fresh = dir.file("fresh.txt");
  CHECK_THROWS_AS(diskify::write_file_atomically(
                      fresh, [](std::ostream&) { throw std::runtime_error("nope"); }),
                  std::runtime_error);
  CHECK(!fs::exists(fresh));
  CHECK(dir.n_entries() == 1);

  // A callback that breaks the stream: Error(io), nothing left behind.
  try {
    diskify::write_file_atomically(fresh, [](std::ostream& out) {
      out << "x";
      out.setstate(std::ios::badbit);
    });
    FAIL_CHECK("no exception");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == ErrorCode::io);
    CHECK(std::string(e.what()).find(fresh + ": cannot write (") == 0);
  }
  CHECK(!fs::exists(fresh));
  CHECK(dir.n_entries() == 1);

  // An unwritable location.
  const std::string nowhere = dir.file("no/such/folder/out.txt");
  try {
    diskify::write_file_atomically(nowhere, [](std::ostream& out) { out << "x"; });
    FAIL_CHECK("no exception");
  } catch (const diskify::Error& e) {
    CHECK(e.code() == ErrorCode::io);
    CHECK(std::string(e.what()).find(nowhere + ": cannot write (") == 0);
  }
}
