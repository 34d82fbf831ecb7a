/// \file render.cpp
/// The software rasterizer behind render(): a visibility pass that keeps, per pixel, the
/// nearest triangle (depth and index), then a shading pass over the pixels that colors each from
/// its triangle (so overdraw on huge meshes costs a depth test, not a shading), then the
/// outlines from the per-pixel region ids.

#include "diskify/render.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "diskify/error.hpp"

namespace diskify {
namespace {

[[noreturn]] void fail(ErrorCode code, const std::string& why) {
  throw Error(code, "render: " + why);
}

void check_options(const RenderOptions& o) {
  if (o.size < 16 || o.size > 8192)
    fail(ErrorCode::invalid_option,
         "picture size must be in 16..8192 pixels, got " + std::to_string(o.size));
  if (!std::isfinite(o.azimuth))
    fail(ErrorCode::invalid_option, "the azimuth must be a finite angle");
  if (!(o.elevation >= -90.0 && o.elevation <= 90.0))
    fail(ErrorCode::invalid_option, "the elevation must be in -90..90 degrees");
  if (o.checker_squares < 1 || o.checker_squares > 4096)
    fail(ErrorCode::invalid_option,
         "checker squares must be in 1..4096, got " + std::to_string(o.checker_squares));
  if (!(o.checker_tint >= 0.0 && o.checker_tint <= 1.0))
    fail(ErrorCode::invalid_option, "the checker tint must be in 0..1");
}

void check_mesh(const UvMesh& mesh) {
  const std::size_t nt = mesh.triangles.size();
  if (!mesh.uv_triangles.empty() && mesh.uv_triangles.size() != nt)
    fail(ErrorCode::invalid_input, "UV mesh has " + std::to_string(mesh.uv_triangles.size()) +
                                       " UV triangles for " + std::to_string(nt) + " triangles");
  if (!mesh.region.empty() && mesh.region.size() != nt)
    fail(ErrorCode::invalid_input, "UV mesh has " + std::to_string(mesh.region.size()) +
                                       " region ids for " + std::to_string(nt) + " triangles");
  const long long np = static_cast<long long>(mesh.points.size());
  const long long nu = static_cast<long long>(mesh.uvs.size());
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      if (v < 0 || v >= np)
        fail(ErrorCode::invalid_input, "triangle " + std::to_string(t) + " has vertex index " +
                                           std::to_string(v) + " out of range");
      if (!mesh.uv_triangles.empty()) {
        const int w = mesh.uv_triangles[t][k];
        if (w < -1 || w >= nu)
          fail(ErrorCode::invalid_input, "triangle " + std::to_string(t) + " has UV index " +
                                             std::to_string(w) + " out of range");
      }
    }
}

bool finite3(const Vec3& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

std::uint8_t to_byte(double x) {
  if (!(x > 0.0)) return 0;  // also NaN
  if (x >= 255.0) return 255;
  return static_cast<std::uint8_t>(std::lround(x));
}

}  // namespace

Image render(const UvMesh& mesh, const RenderOptions& options) {
  check_options(options);
  check_mesh(mesh);
  const int n = options.size;
  const std::size_t pixels = static_cast<std::size_t>(n) * n;
  Image image;
  image.width = image.height = n;
  image.rgb.resize(pixels * 3);
  for (std::size_t i = 0; i < pixels; ++i)
    std::copy(render_background, render_background + 3, image.rgb.data() + 3 * i);
  const std::size_t nt = mesh.triangles.size();
  if (nt == 0) return image;

  // Camera frame: right r, up u, towards the camera d (orthonormal).
  const double az = options.azimuth * M_PI / 180.0, el = options.elevation * M_PI / 180.0;
  const Vec3 d(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const Vec3 r(std::cos(az), 0.0, -std::sin(az));
  const Vec3 u = OpenMesh::cross(d, r);

  // Camera coordinates of the points the triangles use; the fit ignores non-finite points.
  struct Projected {
    double x, y, z;
    bool ok;
  };
  std::vector<Projected> cam(mesh.points.size(), Projected{0.0, 0.0, 0.0, false});
  const double inf = std::numeric_limits<double>::infinity();
  double lo_x = inf, lo_y = inf, hi_x = -inf, hi_y = -inf;
  for (const auto& tri : mesh.triangles)
    for (int v : tri) {
      Projected& c = cam[static_cast<std::size_t>(v)];
      if (c.ok) continue;
      const Vec3& p = mesh.points[static_cast<std::size_t>(v)];
      if (!finite3(p)) continue;
      c = {OpenMesh::dot(p, r), OpenMesh::dot(p, u), OpenMesh::dot(p, d), true};
      lo_x = std::min(lo_x, c.x);
      hi_x = std::max(hi_x, c.x);
      lo_y = std::min(lo_y, c.y);
      hi_y = std::max(hi_y, c.y);
    }
  if (!(lo_x <= hi_x)) return image;  // no finite point at all
  const double extent = std::max(hi_x - lo_x, hi_y - lo_y);
  const double scale = extent > 0.0 && std::isfinite(extent) ? 0.9 * n / extent : 1.0;
  const double mid_x = 0.5 * lo_x + 0.5 * hi_x, mid_y = 0.5 * lo_y + 0.5 * hi_y;
  // Screen position: x to the right, y down, pixel (i, j) has its centre at (i + 0.5, j + 0.5).
  std::vector<Vec2> screen(cam.size());
  for (std::size_t v = 0; v < cam.size(); ++v) {
    if (!cam[v].ok) continue;
    screen[v] = Vec2(0.5 * n + (cam[v].x - mid_x) * scale, 0.5 * n - (cam[v].y - mid_y) * scale);
    if (!std::isfinite(screen[v][0]) || !std::isfinite(screen[v][1])) cam[v].ok = false;
  }

  // Visibility: nearest triangle per pixel (larger z is nearer; the first triangle wins ties).
  std::vector<float> depth(pixels, -std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> owner(pixels, std::numeric_limits<std::uint32_t>::max());
  const double last = n - 1;
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    const std::size_t a = static_cast<std::size_t>(tri[0]), b = static_cast<std::size_t>(tri[1]),
                      c = static_cast<std::size_t>(tri[2]);
    if (!cam[a].ok || !cam[b].ok || !cam[c].ok) continue;
    const Vec2 &pa = screen[a], &pb = screen[b], &pc = screen[c];
    const double area = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
    if (!(std::abs(area) > 0.0)) continue;
    // Pixel centres in the bounding box: i + 0.5 in [x0, x1].
    const double i0 = std::max(0.0, std::ceil(std::min({pa[0], pb[0], pc[0]}) - 0.5));
    const double i1 = std::min(last, std::floor(std::max({pa[0], pb[0], pc[0]}) - 0.5));
    const double j0 = std::max(0.0, std::ceil(std::min({pa[1], pb[1], pc[1]}) - 0.5));
    const double j1 = std::min(last, std::floor(std::max({pa[1], pb[1], pc[1]}) - 0.5));
    if (i0 > i1 || j0 > j1) continue;
    const double s = area > 0.0 ? 1.0 / area : -1.0 / area;  // positive weights inside
    const double sign = area > 0.0 ? 1.0 : -1.0;
    const double za = cam[a].z, zb = cam[b].z, zc = cam[c].z;
    for (int j = static_cast<int>(j0); j <= static_cast<int>(j1); ++j) {
      const double y = j + 0.5;
      for (int i = static_cast<int>(i0); i <= static_cast<int>(i1); ++i) {
        const double x = i + 0.5;
        // Barycentric weights (times |area|) of a, b, c.
        const double wa = sign * ((pc[0] - pb[0]) * (y - pb[1]) - (pc[1] - pb[1]) * (x - pb[0]));
        const double wb = sign * ((pa[0] - pc[0]) * (y - pc[1]) - (pa[1] - pc[1]) * (x - pc[0]));
        const double wc = sign * ((pb[0] - pa[0]) * (y - pa[1]) - (pb[1] - pa[1]) * (x - pa[0]));
        if (wa < 0.0 || wb < 0.0 || wc < 0.0) continue;
        const float z = static_cast<float>((wa * za + wb * zb + wc * zc) * s);
        const std::size_t p = static_cast<std::size_t>(j) * n + i;
        if (z > depth[p]) {
          depth[p] = z;
          owner[p] = static_cast<std::uint32_t>(t);
        }
      }
    }
  }

  // Shading: flat Lambert with a headlight, both sides lit.
  const std::uint8_t grey[3] = {170, 170, 170};
  auto region_rgb = [&](std::size_t t, std::uint8_t rgb[3]) {
    const int reg = mesh.region.empty() ? -1 : mesh.region[t];
    if (reg < 0)
      std::copy(grey, grey + 3, rgb);
    else
      region_color(reg, rgb);
  };
  auto uv_of = [&](std::size_t t, int k) {
    const int w = mesh.uv_triangles[t][k];
    return w < 0 ? Vec2(0.0, 0.0) : mesh.uvs[static_cast<std::size_t>(w)];
  };
  const double squares = options.checker_squares, tint = options.checker_tint;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * n + i;
      if (owner[p] == std::numeric_limits<std::uint32_t>::max()) continue;
      const std::size_t t = owner[p];
      const auto& tri = mesh.triangles[t];
      const Projected &ca = cam[static_cast<std::size_t>(tri[0])],
                      &cb = cam[static_cast<std::size_t>(tri[1])],
                      &cc = cam[static_cast<std::size_t>(tri[2])];
      // The normal in camera coordinates; its z is the cosine towards the camera.
      const Vec3 e1(cb.x - ca.x, cb.y - ca.y, cb.z - ca.z),
          e2(cc.x - ca.x, cc.y - ca.y, cc.z - ca.z);
      const Vec3 normal = OpenMesh::cross(e1, e2);
      const double length = normal.norm();
      const double facing = length > 0.0 ? std::min(1.0, std::abs(normal[2]) / length) : 1.0;
      const double shade = 0.3 + 0.7 * facing;
      std::uint8_t base[3];
      region_rgb(t, base);
      double color[3] = {double(base[0]), double(base[1]), double(base[2])};
      if (options.mode == RenderMode::checker) {
        bool usable = !mesh.uv_triangles.empty();
        Vec2 q(0.0, 0.0);
        if (usable) {
          const Vec2 &pa = screen[static_cast<std::size_t>(tri[0])],
                     &pb = screen[static_cast<std::size_t>(tri[1])],
                     &pc = screen[static_cast<std::size_t>(tri[2])];
          const double x = i + 0.5, y = j + 0.5;
          const double area = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
          const double wa = ((pc[0] - pb[0]) * (y - pb[1]) - (pc[1] - pb[1]) * (x - pb[0])) / area;
          const double wb = ((pa[0] - pc[0]) * (y - pc[1]) - (pa[1] - pc[1]) * (x - pc[0])) / area;
          const double wc = 1.0 - wa - wb;
          q = wa * uv_of(t, 0) + wb * uv_of(t, 1) + wc * uv_of(t, 2);
          usable = std::isfinite(q[0]) && std::isfinite(q[1]) && std::abs(q[0]) < 1e9 &&
                   std::abs(q[1]) < 1e9;
        }
        if (usable) {
          const long long cell = static_cast<long long>(std::floor(q[0] * squares)) +
                                 static_cast<long long>(std::floor(q[1] * squares));
          const double value = (cell & 1) ? 70.0 : 240.0;
          for (double& ch : color) ch = (1.0 - tint) * value + tint * ch;
        } else {
          for (double& ch : color) ch = grey[0];
        }
      }
      for (int k = 0; k < 3; ++k) image.rgb[3 * p + k] = to_byte(color[k] * shade);
    }

  // Outlines: a mesh pixel next to the background (4-neighbours, or the picture's border), or
  // whose right or lower neighbour shows another region.
  if (options.outlines) {
    const int background = std::numeric_limits<int>::min();
    auto key = [&](int i, int j) {
      if (i < 0 || j < 0 || i >= n || j >= n) return background;
      const std::uint32_t t = owner[static_cast<std::size_t>(j) * n + i];
      if (t == std::numeric_limits<std::uint32_t>::max()) return background;
      return mesh.region.empty() ? -1 : std::max(-1, mesh.region[t]);
    };
    std::vector<char> line(pixels, 0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int k = key(i, j);
        if (k == background) continue;
        const int right = key(i + 1, j), down = key(i, j + 1);
        const bool edge = key(i - 1, j) == background || key(i, j - 1) == background ||
                          right == background || down == background || right != k || down != k;
        line[static_cast<std::size_t>(j) * n + i] = edge ? 1 : 0;
      }
    for (std::size_t p = 0; p < pixels; ++p)
      if (line[p])
        for (int k = 0; k < 3; ++k)
          image.rgb[3 * p + k] = static_cast<std::uint8_t>(image.rgb[3 * p + k] * 35 / 100);
  }
  return image;
}

void write_render(const std::string& path, const UvMesh& mesh, const RenderOptions& options) {
  std::string ext;
  const std::size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
    ext = path.substr(dot);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".png")
    throw Error(ErrorCode::invalid_option,
                path + ": a rendering is written as .png, not '" + ext + "'");
  write_png(path, render(mesh, options));
}

}  // namespace diskify
