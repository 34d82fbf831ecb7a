#pragma once
// Hand-built meshes for the tests, as polygon soups (they go through repair like a file would).

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "diskify/io.hpp"

namespace fixtures {

using diskify::Soup;
using diskify::Vec3;

inline Soup tetrahedron() {
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  s.add_face({0, 2, 1});
  s.add_face({0, 1, 3});
  s.add_face({0, 3, 2});
  s.add_face({1, 2, 3});
  return s;
}

/// Icosahedron subdivided `levels` times, projected to the unit sphere.
inline Soup icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back((p[a] + p[b]) * 0.5);
      return mid[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (auto& tri : f) {
      int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f.swap(g);
  }
  Soup s;
  for (auto& q : p) s.points.push_back(q.normalized());
  for (auto& tri : f) s.add_face({tri[0], tri[1], tri[2]});
  return s;
}

/// Parametric grid: (i, j) -> point, with optional wrap in i and/or j; quads split in two.
/// `twist` glues the last column to the first with the row order reversed (Moebius band).
template <class F>
Soup grid(int nu, int nv, bool wrap_u, bool wrap_v, F&& point, bool twist = false) {
  Soup s;
  const int pu = wrap_u ? nu : nu + 1, pv = wrap_v ? nv : nv + 1;
  for (int i = 0; i < pu; ++i)
    for (int j = 0; j < pv; ++j) s.points.push_back(point(i, j));
  auto id = [&](int i, int j) {
    if (twist && i == nu) return 0 * pv + (nv - j);
    return (i % pu) * pv + (j % pv);
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      s.add_face({a, b, c});
      s.add_face({a, c, d});
    }
  return s;
}

inline Soup torus(int nu = 24, int nv = 12, double R = 2.0, double r = 0.7) {
  const double pi = 3.14159265358979323846;
  return grid(nu, nv, true, true, [&](int i, int j) {
    double u = 2 * pi * i / nu, v = 2 * pi * j / nv;
    return Vec3((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                r * std::sin(v));
  });
}

inline Soup open_cylinder(int nu = 24, int nv = 8) {
  const double pi = 3.14159265358979323846;
  return grid(nu, nv, true, false, [&](int i, int j) {
    double u = 2 * pi * i / nu;
    return Vec3(std::cos(u), std::sin(u), 0.25 * j);
  });
}

/// A flat square disk made of a (n x n) grid.
inline Soup disk(int n = 10) {
  return grid(n, n, false, false, [&](int i, int j) { return Vec3(i, j, 0.0); });
}

inline Soup moebius(int nu = 40, int nv = 4) {
  const double pi = 3.14159265358979323846;
  return grid(
      nu, nv, true, false,
      [&](int i, int j) {
        double u = 2 * pi * i / nu, w = (double(j) / nv - 0.5);
        return Vec3((2 + w * std::cos(u / 2)) * std::cos(u),
                    (2 + w * std::cos(u / 2)) * std::sin(u), w * std::sin(u / 2));
      },
      true);
}

/// Boundary of a union of unit cubes (cells[z][y][x] == '#'), triangulated, vertices welded.
/// Used for closed surfaces of any genus made of flat faces (CAD-like).
inline Soup voxels(const std::vector<std::string>& layers_yx, int depth = 1) {
  // layers_yx: rows of one layer, repeated `depth` times along z.
  const int ny = static_cast<int>(layers_yx.size()), nx = static_cast<int>(layers_yx[0].size());
  auto filled = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < depth && layers_yx[y][x] == '#';
  };
  Soup s;
  std::map<std::tuple<int, int, int>, int> ids;
  auto vid = [&](int x, int y, int z) {
    auto key = std::make_tuple(x, y, z);
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    s.points.push_back(Vec3(x, y, z));
    return ids[key] = static_cast<int>(s.points.size()) - 1;
  };
  auto quad = [&](std::array<std::array<int, 3>, 4> q) {
    int a = vid(q[0][0], q[0][1], q[0][2]), b = vid(q[1][0], q[1][1], q[1][2]),
        c = vid(q[2][0], q[2][1], q[2][2]), d = vid(q[3][0], q[3][1], q[3][2]);
    s.add_face({a, b, c});
    s.add_face({a, c, d});
  };
  for (int z = 0; z < depth; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (!filled(x, y, z)) continue;
        // Outward-facing quads, counter-clockwise seen from outside.
        if (!filled(x - 1, y, z))
          quad({{{x, y, z}, {x, y, z + 1}, {x, y + 1, z + 1}, {x, y + 1, z}}});
        if (!filled(x + 1, y, z))
          quad({{{x + 1, y, z}, {x + 1, y + 1, z}, {x + 1, y + 1, z + 1}, {x + 1, y, z + 1}}});
        if (!filled(x, y - 1, z))
          quad({{{x, y, z}, {x + 1, y, z}, {x + 1, y, z + 1}, {x, y, z + 1}}});
        if (!filled(x, y + 1, z))
          quad({{{x, y + 1, z}, {x, y + 1, z + 1}, {x + 1, y + 1, z + 1}, {x + 1, y + 1, z}}});
        if (!filled(x, y, z - 1))
          quad({{{x, y, z}, {x, y + 1, z}, {x + 1, y + 1, z}, {x + 1, y, z}}});
        if (!filled(x, y, z + 1))
          quad({{{x, y, z + 1}, {x + 1, y, z + 1}, {x + 1, y + 1, z + 1}, {x, y + 1, z + 1}}});
      }
  return s;
}

inline Soup voxel_torus() {
  return voxels({"###", "#.#", "###"});
}
inline Soup double_torus() {
  return voxels({"#####", "#.#.#", "#####"});
}
inline Soup triple_torus() {
  return voxels({"#######", "#.#.#.#", "#######"});
}

/// Sphere with three holes (pair of pants): an icosphere minus three far-apart faces' fans.
inline Soup pair_of_pants() {
  Soup ico = icosphere(2), s;
  s.points = ico.points;
  // Remove every face touching one of three vertices spread over the sphere.
  const int holes[3] = {0, 3, 8};
  for (std::size_t f = 0; f < ico.n_faces(); ++f) {
    const int* v = ico.face(f);
    bool touch = false;
    for (int h : holes)
      for (int k = 0; k < 3; ++k) touch = touch || v[k] == h;
    if (!touch) s.add_face({v[0], v[1], v[2]});
  }
  return s;
}

/// Two triangles sharing a single vertex (a bowtie): a non-manifold vertex.
inline Soup bowtie() {
  Soup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  s.add_face({0, 1, 2});
  s.add_face({0, 3, 4});
  return s;
}

/// Three triangles sharing one edge (a fin): a non-manifold edge.
inline Soup fin() {
  Soup s;
  s.points = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {-1, 0.5, 0}, {-1, -0.5, 0}};
  s.add_face({0, 1, 2});
  s.add_face({1, 0, 3});
  s.add_face({1, 0, 4});
  return s;
}

/// A flat grid with one zero-area (collinear) triangle, one zero-length edge and one face with a
/// repeated vertex index.
inline Soup degenerate() {
  Soup s = disk(4);
  const int n = static_cast<int>(s.points.size());
  s.points.push_back(Vec3(0, -1, 0));
  s.points.push_back(Vec3(2, -1, 0));
  s.points.push_back(Vec3(4, -1, 0));  // collinear with the two above
  s.points.push_back(Vec3(4, -1, 0));  // duplicate position: zero-length edge
  // Collinear zero-area triangle glued to the grid's bottom row.
  s.add_face({n, n + 1, n + 2});
  s.add_face({0, n + 1, n});
  s.add_face({0, 5, n + 1});  // grid vertex (1, 0) has index 5 in a 5x5 grid
  s.add_face({n + 2, n + 3, 20});
  s.add_face({1, 1, 2});  // repeated index: skipped
  return s;
}

/// Several components: a tetrahedron, a torus and a disk, with no shared vertices.
inline Soup several_components() {
  Soup s = tetrahedron();
  auto append = [&](const Soup& o, Vec3 shift) {
    const int base = static_cast<int>(s.points.size());
    for (auto p : o.points) s.points.push_back(p + shift);
    for (std::size_t f = 0; f < o.n_faces(); ++f) {
      std::vector<int> idx;
      for (int k = 0; k < o.degree(f); ++k) idx.push_back(o.face(f)[k] + base);
      s.add_face(idx);
    }
  };
  append(torus(16, 8), Vec3(5, 0, 0));
  append(disk(5), Vec3(0, 10, 0));
  return s;
}

/// Polygons that name a vertex twice, as exporters write them. A flat 4 x 3 grid of unit quads
/// (a disk, vertex (i, j) = 5 j + i) whose bottom row is written as the pentagons a b b c d,
/// a b c d d, a a b c d and, for the last quad, the triangle a b c and the quad a c d d; beside
/// it a regular 16-gon of radius 1 written as an 18-gon with corners 5 and 11 doubled; a face
/// a b a on two grid vertices; and a face x y x on two vertices (20, 21) that no other face uses.
/// Fan triangles with a repeated corner: 4 in the grid, 2 in the 18-gon, 1 each in a b a and
/// x y x; every other fan triangle is a real one (24 in the grid, 14 in the 16-gon).
inline Soup repeated_corner_polygons() {
  Soup s;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 5; ++i) s.points.push_back(Vec3(i, j, 0));
  s.points.push_back(Vec3(2, 5, 0));  // 20 = x
  s.points.push_back(Vec3(3, 5, 0));  // 21 = y
  auto v = [](int i, int j) { return 5 * j + i; };
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      const int a = v(i, j), b = v(i + 1, j), c = v(i + 1, j + 1), d = v(i, j + 1);
      if (j > 0)
        s.add_face({a, b, c, d});
      else if (i == 0)
        s.add_face({a, b, b, c, d});
      else if (i == 1)
        s.add_face({a, b, c, d, d});
      else if (i == 2)
        s.add_face({a, a, b, c, d});
      else {
        s.add_face({a, b, c});
        s.add_face({a, c, d, d});
      }
    }
  const double pi = 3.14159265358979323846;
  const int base = static_cast<int>(s.points.size());
  for (int k = 0; k < 16; ++k)
    s.points.push_back(Vec3(10 + std::cos(2 * pi * k / 16), std::sin(2 * pi * k / 16), 0));
  std::vector<int> gon;
  for (int k = 0; k < 16; ++k) {
    gon.push_back(base + k);
    if (k == 5 || k == 11) gon.push_back(base + k);
  }
  s.add_face(gon);
  s.add_face({v(1, 1), v(2, 1), v(1, 1)});
  s.add_face({20, 21, 20});
  return s;
}

/// `soup` with the winding of some faces reversed, as STL exporters write facets:
/// (v0, v1, ..., vn-1) -> (v0, vn-1, ..., v1), so a triangle (a, b, c) becomes (a, c, b). Each
/// face is reversed with probability `fraction` (std::mt19937 with `seed`, whose output the
/// standard fixes). `reversed`, if given, receives a flag per face.
inline Soup misoriented(const Soup& soup, double fraction, unsigned seed,
                        std::vector<char>* reversed = nullptr) {
  std::mt19937 random(seed);
  Soup out;
  out.points = soup.points;
  if (reversed) reversed->assign(soup.n_faces(), 0);
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* idx = soup.face(f);
    std::vector<int> face(idx, idx + soup.degree(f));
    if (static_cast<double>(random()) < fraction * 4294967296.0 && face.size() > 2) {
      std::reverse(face.begin() + 1, face.end());
      if (reversed) (*reversed)[f] = 1;
    }
    out.add_face(face);
  }
  return out;
}

}  // namespace fixtures
