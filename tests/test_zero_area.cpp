// Tests of the last guarantees of make_atlas (issue 13, items 2 and 3): no UV triangle of zero
// area on a triangle with 3D area, in both pipelines and with every method (split_zero_area),
// and a method whose map is unusable falls back instead of failing the run.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/io.hpp"
#include "diskify/parameterize.hpp"
#include "diskify/zero_area.hpp"
#include "fixtures.hpp"

namespace {

using diskify::Soup;
using diskify::Vec2;
using diskify::Vec3;

constexpr double kPi = 3.14159265358979323846;

/// A tube of radius r and length `length` (n sides, `rings` + 1 rings), open at z = 0 and closed
/// at z = length by a fan to an apex: a disk whose fixed-boundary map shrinks the closed end
/// exponentially with length / r.
Soup closed_tube(int n, int rings, double length, double r) {
  Soup s;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < n; ++i)
      s.points.push_back(
          Vec3(r * std::cos(2 * kPi * i / n), r * std::sin(2 * kPi * i / n), length * j / rings));
  s.points.push_back(Vec3(0, 0, length + 0.5 * r));
  const int apex = static_cast<int>(s.points.size()) - 1;
  auto id = [n](int i, int j) { return j * n + (i % n); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < n; ++i) {
      s.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  for (int i = 0; i < n; ++i) s.add_face({id(i, rings), id(i + 1, rings), apex});
  return s;
}

const diskify::ParamMethod kMethods[] = {
    diskify::ParamMethod::tutte, diskify::ParamMethod::mvc,  diskify::ParamMethod::harmonic,
    diskify::ParamMethod::lscm,  diskify::ParamMethod::arap, diskify::ParamMethod::slim};

/// Every final UV is finite and inside [0,1]^2.
int uvs_outside(diskify::Mesh& mesh) {
  auto uv = diskify::halfedge_uv(mesh);
  int outside = 0;
  for (auto f : mesh.faces())
    for (auto h : mesh.fh_range(f))
      if (!(uv[h][0] >= 0 && uv[h][0] <= 1 && uv[h][1] >= 0 && uv[h][1] <= 1)) ++outside;
  return outside;
}

}  // namespace

TEST_CASE("zero_area_faces: the definition on a hand-built chart") {
  // Two triangles in one chart: one with its full UV area, one collapsed to a segment; a
  // third, collinear in 3D (no 3D area) and collapsed in UV, is not counted.
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0, 0}};
  s.add_face({0, 1, 2});
  s.add_face({1, 3, 2});
  s.add_face({0, 4, 1});  // collinear: 0, 1, 4 on the x axis
  diskify::Mesh mesh = checks::build_mesh(s);
  checks::set_regions(mesh, [](int, const Vec3&) { return 0; });
  auto uv = diskify::halfedge_uv(mesh);
  const Vec2 at[5] = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), Vec2(0.5, 0.5), Vec2(2, 0)};
  for (auto f : mesh.faces())
    for (auto h : mesh.fh_range(f)) uv[h] = at[mesh.to_vertex_handle(h).idx()];
  // Face 1 = (1, 3, 2) with 3 at (0.5, 0.5): on the segment from 1 to 2, zero area.
  CHECK(diskify::zero_area_faces(mesh) == std::vector<int>{1});
  for (auto h : mesh.fh_range(OpenMesh::FaceHandle(1)))
    if (mesh.to_vertex_handle(h).idx() == 3) uv[h] = Vec2(0.5, 0.5 + 1e-6);
  CHECK(diskify::zero_area_faces(mesh).empty());
}

TEST_CASE("make_atlas: a long tube closed at one end ends with no zero-area UV triangle") {
  const Soup tube = closed_tube(12, 90, 30.0, 0.5);
  for (const bool keep_squeezed : {true, false})
    for (const diskify::Pipeline pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut})
      for (const diskify::ParamMethod method : kMethods) {
        const std::string name = std::string(diskify::to_string(pipeline)) + " " +
                                 diskify::to_string(method) +
                                 (keep_squeezed ? " keep-squeezed" : "");
        CAPTURE(name);
        diskify::AtlasOptions options;
        options.pipeline = pipeline;
        options.parameterize.method = method;
        options.split_squeezed = !keep_squeezed;
        diskify::AtlasResult r;
        diskify::make_atlas(tube, options, r);
        diskify::Mesh& mesh = r.repaired.mesh;
        CHECK(diskify::zero_area_faces(mesh).empty());
        CHECK(r.zero_area.remaining == 0);
        CHECK(r.parameterization.degenerate_triangles == 0);
        CHECK(uvs_outside(mesh) == 0);
        CHECK(r.parameterization.charts == static_cast<std::size_t>(checks::region_count(mesh)));
        // Without the squeeze rounds the fixed-boundary cut maps do squeeze the tube: the pass
        // had work to do (so this test can fail).
        if (keep_squeezed && pipeline == diskify::Pipeline::cut &&
            method == diskify::ParamMethod::tutte) {
          CHECK(r.zero_area.found > 100);
          CHECK(r.zero_area.rounds > 0);
        }
      }
}

TEST_CASE("parameterize: a strip without 3D area gets a finite map with area") {
  // A strip whose corners all lie on one line (no 3D area), without repair: lscm pins two
  // vertices and maps the rest onto their line (zero UV area); the driver falls back.
  Soup s;
  for (int i = 0; i < 6; ++i) {
    s.points.push_back(Vec3(i, 0, 0));
    s.points.push_back(Vec3(i + 0.5, 0, 0));
  }
  for (int i = 0; i < 5; ++i) {
    s.add_face({2 * i, 2 * i + 2, 2 * i + 3});
    s.add_face({2 * i, 2 * i + 3, 2 * i + 1});
  }
  for (const diskify::ParamMethod method :
       {diskify::ParamMethod::lscm, diskify::ParamMethod::arap, diskify::ParamMethod::slim}) {
    CAPTURE(diskify::to_string(method));
    diskify::Mesh mesh = checks::build_mesh(s);
    checks::set_regions(mesh, [](int, const Vec3&) { return 0; });
    diskify::ParameterizeOptions o;
    o.method = method;
    const diskify::ParameterizeResult r = diskify::parameterize(mesh, o);
    auto uv = diskify::halfedge_uv(mesh);
    double area = 0.0;
    for (auto f : mesh.faces()) {
      auto h0 = mesh.halfedge_handle(f), h1 = mesh.next_halfedge_handle(h0),
           h2 = mesh.next_halfedge_handle(h1);
      const Vec2 a = uv[h0], b = uv[h1], c = uv[h2];
      CHECK(std::isfinite(a[0]));
      area += 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
    }
    CHECK(area > 0.0);
    CHECK(r.fallbacks == r.fallbacks_to_mvc + r.fallbacks_to_tutte);
  }
}

TEST_CASE("make_atlas: hostile components never fail a method") {
  // Tiny components next to a unit one (areas down to the subnormal range), a needle strip and
  // a collinear triangle: every method and both pipelines give UVs in [0,1]^2.
  for (const double size : {1e-12, 1e-100, 1e-155, 1e-160}) {
    Soup s = fixtures::disk(6);
    auto add = [&](std::vector<Vec3> p, std::vector<std::array<int, 3>> f) {
      const int base = static_cast<int>(s.points.size());
      for (const Vec3& q : p) s.points.push_back(q);
      for (auto t : f) s.add_face({base + t[0], base + t[1], base + t[2]});
    };
    add({{10, 0, 0}, {10 + size, 0, 0}, {10, size, 0}}, {{0, 1, 2}});
    add({{0, 0, 20}, {size, 0, 20}, {0, size, 20}, {0, 0, 20 + size}},
        {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
    add({{0, 20, 0}, {100, 20, 0}, {0, 20 + size, 0}, {100, 20 + size, size}},
        {{0, 1, 3}, {0, 3, 2}});
    add({{30, 0, 0}, {31, 0, 0}, {32, 0, 0}}, {{0, 1, 2}});
    for (const diskify::Pipeline pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut})
      for (const diskify::ParamMethod method : kMethods) {
        const std::string name = std::to_string(size) + " " + diskify::to_string(pipeline) + " " +
                                 diskify::to_string(method);
        CAPTURE(name);
        diskify::AtlasOptions options;
        options.pipeline = pipeline;
        options.parameterize.method = method;
        diskify::AtlasResult r;
        CHECK_NOTHROW(diskify::make_atlas(s, options, r));
        CHECK(uvs_outside(r.repaired.mesh) == 0);
        CHECK(r.pack_fallback.empty());
        // Before packing (in chart units; a chart 1e-100 the size of the others may round to a
        // point at one texel density).
        CHECK(r.zero_area.remaining == 0);
        CHECK(r.parameterization.degenerate_triangles == 0);
      }
  }
}

TEST_CASE("make_atlas: no zero-area UV triangle on the shared meshes") {
  const std::vector<std::string> files = checks::shared_mesh_files();
  if (files.empty()) {
    MESSAGE("DISKIFY_SHARED_MESHES not set: skipping");
    return;
  }
  // The default method on every mesh below 1 MB (CI time), both pipelines.
  int meshes = 0;
  for (const std::string& path : files) {
    if (std::filesystem::file_size(path) > 1000000) continue;
    CAPTURE(path);
    const Soup soup = diskify::read_soup(path);
    for (const diskify::Pipeline pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
      CAPTURE(diskify::to_string(pipeline));
      diskify::AtlasOptions options;
      options.pipeline = pipeline;
      diskify::AtlasResult r;
      try {
        diskify::make_atlas(soup, options, r);
      } catch (const diskify::Error& e) {
        MESSAGE(e.what());  // unusable input (no face survives repair) is the only allowed error
        CHECK(e.code() == diskify::ErrorCode::invalid_input);
        continue;
      }
      CHECK(r.zero_area.remaining == 0);
      CHECK(r.parameterization.degenerate_triangles == 0);
      CHECK(uvs_outside(r.repaired.mesh) == 0);
    }
    ++meshes;
  }
  CHECK(meshes >= 10);
}
