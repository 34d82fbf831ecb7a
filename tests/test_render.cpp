// Tests of render.hpp: coverage and colors of a quad seen head-on, the z-buffer, the checker
// texture, the camera fit, robustness (empty, degenerate, flat, non-finite), the PNG written and
// reloaded with stb_image, determinism, option checks.

#include <doctest/doctest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>

#include "diskify/error.hpp"
#include "diskify/render.hpp"
#include "fixtures.hpp"

namespace fs = std::filesystem;

namespace {

using diskify::Image;
using diskify::RenderOptions;
using diskify::UvMesh;
using diskify::Vec2;
using diskify::Vec3;
using Rgb = std::array<int, 3>;

/// The unit square at height z, two triangles, UVs = (x, y), both in region `region`.
UvMesh quad(double z = 0.0, int region = 3, bool flip = false) {
  UvMesh m;
  m.points = {{0, 0, z}, {1, 0, z}, {1, 1, z}, {0, 1, z}};
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  if (flip) m.triangles = {{0, 2, 1}, {0, 3, 2}};
  m.uv_triangles = m.triangles;
  m.region = {region, region};
  return m;
}

/// Appends `b` to `a` (indices shifted).
void append(UvMesh& a, const UvMesh& b) {
  const int np = static_cast<int>(a.points.size()), nu = static_cast<int>(a.uvs.size());
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.uvs.insert(a.uvs.end(), b.uvs.begin(), b.uvs.end());
  for (std::size_t t = 0; t < b.triangles.size(); ++t) {
    a.triangles.push_back({b.triangles[t][0] + np, b.triangles[t][1] + np, b.triangles[t][2] + np});
    a.uv_triangles.push_back(
        {b.uv_triangles[t][0] + nu, b.uv_triangles[t][1] + nu, b.uv_triangles[t][2] + nu});
    a.region.push_back(b.region[t]);
  }
}

RenderOptions head_on(int size = 100) {
  RenderOptions o;
  o.size = size;
  o.azimuth = 0.0;
  o.elevation = 0.0;
  return o;
}

Rgb at(const Image& image, int x, int y) {
  const std::uint8_t* p = image.rgb.data() + (static_cast<std::size_t>(y) * image.width + x) * 3;
  return {p[0], p[1], p[2]};
}

Rgb color_of(int region) {
  std::uint8_t c[3];
  diskify::region_color(region, c);
  return {c[0], c[1], c[2]};
}

const Rgb background = {diskify::render_background[0], diskify::render_background[1],
                        diskify::render_background[2]};

std::size_t covered(const Image& image) {
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) n += at(image, x, y) != background ? 1 : 0;
  return n;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class F>
void expect_error(F&& f, diskify::ErrorCode code) {
  bool thrown = false;
  try {
    f();
  } catch (const diskify::Error& e) {
    thrown = true;
    CHECK(e.code() == code);
  }
  CHECK(thrown);
}

/// A subdivided icosahedron as a UvMesh, region = triangle index mod 5, UVs from the sphere's
/// longitude/latitude.
UvMesh sphere(int levels) {
  const diskify::Soup s = fixtures::icosphere(levels);
  UvMesh m;
  m.points = s.points;
  for (const Vec3& p : s.points)
    m.uvs.push_back(Vec2(std::atan2(p[2], p[0]) / (2 * M_PI) + 0.5, 0.5 + 0.5 * p[1]));
  for (std::size_t f = 0; f < s.n_faces(); ++f) {
    const int* v = s.face(f);
    m.triangles.push_back({v[0], v[1], v[2]});
    m.uv_triangles.push_back({v[0], v[1], v[2]});
    m.region.push_back(static_cast<int>(f % 5));
  }
  return m;
}

}  // namespace

TEST_CASE("render: a quad seen head-on covers the pixels it should, in its region's color") {
  for (bool flip : {false, true}) {  // the back face is lit like the front face
    CAPTURE(flip);
    const Image image = diskify::render(quad(0.0, 3, flip), head_on());
    REQUIRE(image.width == 100);
    REQUIRE(image.height == 100);
    REQUIRE(image.rgb.size() == 100u * 100u * 3u);
    // The fit leaves a 5% margin: the square spans pixels 5 .. 94 in x and y.
    CHECK(covered(image) == 90u * 90u);
    CHECK(at(image, 4, 50) == background);
    CHECK(at(image, 95, 50) == background);
    CHECK(at(image, 50, 4) == background);
    CHECK(at(image, 50, 95) == background);
    // Facing the camera: exactly the region's color; the silhouette pixels are darkened.
    CHECK(at(image, 50, 50) == color_of(3));
    CHECK(at(image, 6, 6) == color_of(3));
    CHECK(at(image, 93, 93) == color_of(3));
    const Rgb rim = at(image, 5, 50);
    CHECK(rim != color_of(3));
    CHECK(rim[0] <= color_of(3)[0]);
    RenderOptions plain = head_on();
    plain.outlines = false;
    CHECK(at(diskify::render(quad(0.0, 3, flip), plain), 5, 50) == color_of(3));
  }
  // Region -1 is grey; an x-axis point to the right, the y-axis up: a triangle in the lower
  // left half shows in the lower left of the picture.
  UvMesh half = quad(0.0, -1);
  half.triangles.pop_back();
  half.uv_triangles.pop_back();
  half.region.pop_back();  // (0,0) (1,0) (1,1): below the diagonal y = x
  const Image image = diskify::render(half, head_on());
  CHECK(at(image, 80, 70) == Rgb{170, 170, 170});
  CHECK(at(image, 20, 30) == background);
}

TEST_CASE("render: the nearer triangle hides the farther one, whatever the order") {
  // Two quads, one at z = 0 (region 1) and one at z = 0.5 (region 2, nearer the camera at +z),
  // the nearer one shifted right by half: the overlap shows region 2.
  for (bool near_first : {false, true}) {
    CAPTURE(near_first);
    UvMesh nearer = quad(0.5, 2);
    for (Vec3& p : nearer.points) p[0] += 0.5;
    UvMesh m = near_first ? nearer : quad(0.0, 1);
    append(m, near_first ? quad(0.0, 1) : nearer);
    RenderOptions o = head_on(150);
    o.outlines = false;
    const Image image = diskify::render(m, o);
    // x from 0 to 1.5 over pixels 7.5 .. 142.5; the overlap x in (0.5, 1) is pixels 53 .. 97.
    CHECK(at(image, 30, 75) == color_of(1));
    CHECK(at(image, 75, 75) == color_of(2));
    CHECK(at(image, 120, 75) == color_of(2));
  }
}

TEST_CASE("render: checker mode alternates squares in UV space") {
  RenderOptions o = head_on();
  o.mode = diskify::RenderMode::checker;
  o.checker_squares = 2;
  o.checker_tint = 0.0;
  o.outlines = false;
  const Image image = diskify::render(quad(), o);
  // Picture rows go down, v goes up: pixel (25, 25) is u ~ 0.25, v ~ 0.75, square (0, 1).
  const Rgb dark = {70, 70, 70}, light = {240, 240, 240};
  CHECK(at(image, 25, 25) == dark);
  CHECK(at(image, 75, 25) == light);
  CHECK(at(image, 25, 75) == light);
  CHECK(at(image, 75, 75) == dark);
  // Along a row, the color changes once, at u = 0.5 (x = 50).
  int changes = 0;
  for (int x = 11; x < 90; ++x) changes += at(image, x, 30) != at(image, x - 1, 30) ? 1 : 0;
  CHECK(changes == 1);
  // 16 squares: 16 changes along the row across the quad.
  o.checker_squares = 16;
  o.size = 400;
  const Image fine = diskify::render(quad(), o);
  changes = 0;
  for (int x = 21; x < 380; ++x) changes += at(fine, x, 200) != at(fine, x - 1, 200) ? 1 : 0;
  CHECK(changes == 15);
  // The tint mixes the region's color in.
  o.checker_squares = 2;
  o.size = 100;
  o.checker_tint = 0.5;
  const Image tinted = diskify::render(quad(0.0, 3), o);
  const Rgb c = color_of(3);
  for (int k = 0; k < 3; ++k) CHECK(at(tinted, 75, 25)[k] == std::lround(0.5 * 240 + 0.5 * c[k]));
  // Without UVs (or non-finite ones) the checker is grey, not garbage.
  UvMesh no_uv = quad();
  no_uv.uv_triangles.clear();
  CHECK(at(diskify::render(no_uv, o), 50, 50) == Rgb{170, 170, 170});
  UvMesh nan_uv = quad();
  nan_uv.uvs[2] = Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0);
  CHECK(at(diskify::render(nan_uv, o), 60, 60) == Rgb{170, 170, 170});
}

TEST_CASE("render: empty, degenerate, flat and non-finite meshes") {
  const RenderOptions o;
  auto all_background = [&](const Image& image) {
    return image.width == o.size && image.height == o.size && covered(image) == 0;
  };
  CHECK(all_background(diskify::render(UvMesh{}, o)));
  // Only zero-area triangles (a repeated corner, three collinear points).
  UvMesh degenerate;
  degenerate.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 1}};
  degenerate.uvs = {{0, 0}};
  degenerate.triangles = {{0, 1, 2}, {3, 3, 0}};
  degenerate.uv_triangles = {{0, 0, 0}, {-1, -1, -1}};
  degenerate.region = {0, 1};
  CHECK(all_background(diskify::render(degenerate, o)));
  // A non-finite corner: that triangle is skipped, the fit ignores the point.
  UvMesh with_nan = quad();
  with_nan.points.push_back(Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  with_nan.triangles.push_back({0, 1, 4});
  with_nan.uv_triangles.push_back({0, 1, 2});
  with_nan.region.push_back(5);
  CHECK(diskify::render(with_nan, head_on()).rgb == diskify::render(quad(), head_on()).rgb);
  // A flat mesh seen edge-on is a line of no area: nothing to draw, nothing breaks.
  RenderOptions side = head_on();
  side.azimuth = 90.0;
  CHECK(covered(diskify::render(quad(), side)) == 0);
  // Seen from the default 3/4 view it covers a good part of the picture.
  CHECK(covered(diskify::render(quad(), o)) > std::size_t(o.size * o.size / 4));
  // Straight from above and below (elevation +-90): the square fills the fit.
  for (double el : {90.0, -90.0}) {
    UvMesh ground = quad();
    for (Vec3& p : ground.points) std::swap(p[1], p[2]);  // the unit square in the xz-plane
    RenderOptions top = head_on();
    top.elevation = el;
    CHECK(covered(diskify::render(ground, top)) == 90u * 90u);
  }
  // Empty lists of regions and UVs are allowed; lists of the wrong length are not.
  UvMesh bare = quad();
  bare.region.clear();
  bare.uv_triangles.clear();
  CHECK(at(diskify::render(bare, head_on()), 50, 50) == Rgb{170, 170, 170});
  UvMesh wrong = quad();
  wrong.region.pop_back();
  expect_error([&] { diskify::render(wrong); }, diskify::ErrorCode::invalid_input);
  wrong = quad();
  wrong.triangles[1][2] = 7;
  expect_error([&] { diskify::render(wrong); }, diskify::ErrorCode::invalid_input);
  wrong = quad();
  wrong.uv_triangles[1][2] = 4;
  expect_error([&] { diskify::render(wrong); }, diskify::ErrorCode::invalid_input);
}

TEST_CASE("render: a sphere fills a disk of the picture, every region visible") {
  const UvMesh m = sphere(4);
  for (auto mode : {diskify::RenderMode::regions, diskify::RenderMode::checker}) {
    RenderOptions o;
    o.size = 256;
    o.mode = mode;
    const Image image = diskify::render(m, o);
    // The projection of a unit sphere is a disk of radius 0.45 * 256 pixels.
    const double disk = M_PI * 0.45 * 256 * 0.45 * 256;
    CHECK(std::abs(double(covered(image)) - disk) < 0.03 * disk);
    if (mode == diskify::RenderMode::regions) {
      // Every region shows, as its color times a shade in 0.3 .. 1 (+-2 for the rounding).
      std::set<int> seen;
      for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
          const Rgb p = at(image, x, y);
          for (int r = 0; r < 5; ++r) {
            const Rgb c = color_of(r);
            const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            const double s = (p[0] * c[0] + p[1] * c[1] + p[2] * c[2]) / cc;
            bool close = s >= 0.29 && s <= 1.01;
            for (int k = 0; k < 3; ++k) close = close && std::abs(p[k] - s * c[k]) <= 2.0;
            if (close) seen.insert(r);
          }
        }
      CHECK(seen == std::set<int>{0, 1, 2, 3, 4});
    }
  }
}

TEST_CASE("render: the PNG reloads with the right size and pixels; output is deterministic") {
  const fs::path dir = fs::temp_directory_path() / ("diskify-render-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const UvMesh m = sphere(3);
  RenderOptions o;
  o.size = 123;
  o.mode = diskify::RenderMode::checker;
  const std::string a = (dir / "a.png").string(), b = (dir / "b.PNG").string();
  diskify::write_render(a, m, o);
  diskify::write_render(b, m, o);
  const std::string bytes = slurp(a);
  CHECK(!bytes.empty());
  CHECK(bytes == slurp(b));
  CHECK(diskify::render(m, o).rgb == diskify::render(m, o).rgb);
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels =
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                            static_cast<int>(bytes.size()), &w, &h, &channels, 3);
  REQUIRE(pixels != nullptr);
  CHECK(w == 123);
  CHECK(h == 123);
  CHECK(channels == 3);
  const Image image = diskify::render(m, o);
  CHECK(std::equal(image.rgb.begin(), image.rgb.end(), pixels));
  stbi_image_free(pixels);
  // No temporary left behind; bad options and extensions are errors, and write nothing.
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  expect_error([&] { diskify::write_render((dir / "c.jpg").string(), m, o); },
               diskify::ErrorCode::invalid_option);
  CHECK_FALSE(fs::exists(dir / "c.jpg"));
  RenderOptions bad = o;
  bad.size = 8;
  expect_error([&] { diskify::render(m, bad); }, diskify::ErrorCode::invalid_option);
  bad = o;
  bad.elevation = 91.0;
  expect_error([&] { diskify::render(m, bad); }, diskify::ErrorCode::invalid_option);
  bad = o;
  bad.checker_squares = 0;
  expect_error([&] { diskify::render(m, bad); }, diskify::ErrorCode::invalid_option);
  bad = o;
  bad.checker_tint = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { diskify::render(m, bad); }, diskify::ErrorCode::invalid_option);
  diskify::Image broken;
  broken.width = broken.height = 4;
  expect_error([&] { diskify::write_png((dir / "d.png").string(), broken); },
               diskify::ErrorCode::invalid_input);
  fs::remove_all(dir);
}
