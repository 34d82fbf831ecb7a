// End-to-end tests of diskify-segment: the bundled mesh always, every mesh of the shared folder
// when DISKIFY_SHARED_MESHES names it (CI sets it), and bad input.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "checks.hpp"
#include "diskify/io.hpp"
#include "diskify/metrics.hpp"
#include "diskify/repair.hpp"
#include "fixtures.hpp"

namespace fs = std::filesystem;

namespace {

struct ObjUv {
  std::vector<diskify::Vec3> v;
  std::size_t vt = 0;
  std::vector<std::array<int, 3>> f, ft;  // 0-based
};

ObjUv parse_obj(const std::string& path) {
  ObjUv o;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      double x, y, z;
      s >> x >> y >> z;
      o.v.emplace_back(x, y, z);
    } else if (tag == "vt") {
      ++o.vt;
    } else if (tag == "f") {
      std::array<int, 3> a{}, b{};
      std::string corner;
      int n = 0;
      while (s >> corner) {
        REQUIRE(n < 3);
        const auto slash = corner.find('/');
        REQUIRE(slash != std::string::npos);
        a[n] = std::stoi(corner.substr(0, slash)) - 1;
        b[n] = std::stoi(corner.substr(slash + 1)) - 1;
        ++n;
      }
      REQUIRE(n == 3);
      o.f.push_back(a);
      o.ft.push_back(b);
    }
  }
  return o;
}

int run_tool(const std::string& args, const char* tool = DISKIFY_SEGMENT_TOOL) {
  const std::string cmd = std::string(tool) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("diskify-test-" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

/// The `vt` lines of an OBJ.
std::vector<diskify::Vec2> read_vt(const std::string& path) {
  std::vector<diskify::Vec2> vt;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("vt ", 0) == 0) {
      std::istringstream ls(line.substr(3));
      double u, v;
      ls >> u >> v;
      vt.emplace_back(u, v);
    }
  return vt;
}

double uv_signed_area(const std::vector<diskify::Vec2>& vt, const std::array<int, 3>& c) {
  const auto a = vt[c[0]], b = vt[c[1]], d = vt[c[2]];
  return (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
}

/// Runs a tool on `input` (with `options`) and checks the output OBJ: same v (bit-exact) and f
/// (fan triangles, input order; with --reorient, the faces repair reoriented as (v0, v2, v1))
/// as the input, every chart (edge-connected through shared UV corners) a disk by the
/// independent check, and no flipped UV triangle but, without --reorient, the reoriented faces,
/// which wind clockwise relative to the file's winding. Returns the number of charts.
int check_uv_output(const std::string& input, const fs::path& dir, const char* tool,
                    const std::string& options = "") {
  const std::string out = (dir / "out.obj").string();
  REQUIRE(run_tool("'" + input + "' -q -o '" + out + "' " + options, tool) == 0);
  const bool reorient = options.find("--reorient") != std::string::npos;
  const diskify::Soup soup = diskify::read_soup(input);
  const std::size_t reoriented = diskify::repair(soup).report.reoriented_faces;
  const ObjUv obj = parse_obj(out);
  REQUIRE(obj.v.size() == soup.n_vertices());
  for (std::size_t i = 0; i < soup.n_vertices(); ++i) REQUIRE(obj.v[i] == soup.points[i]);
  std::size_t t = 0, swapped = 0;
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    for (int i = 1; i + 1 < soup.degree(f); ++i, ++t) {
      REQUIRE(t < obj.f.size());
      const std::array<int, 3> expect{v[0], v[i], v[i + 1]}, turned{v[0], v[i + 1], v[i]};
      const bool distinct = v[0] != v[i] && v[i] != v[i + 1] && v[i + 1] != v[0];
      if (reorient && distinct && obj.f[t] == turned) {
        ++swapped;
        continue;
      }
      REQUIRE(obj.f[t] == expect);
    }
  }
  REQUIRE(t == obj.f.size());
  CHECK(swapped == (reorient ? reoriented : 0));
  const std::vector<diskify::Vec2> vt = read_vt(out);
  REQUIRE(vt.size() == obj.vt);
  // Charts: the UV mesh (vertices = vt) split into edge-connected components; each a disk. A
  // triangle that winds clockwise in UV (a reoriented face in the file's order) is added the
  // other way round.
  checks::SimpleMesh uv;
  for (std::size_t i = 0; i < obj.vt; ++i) uv.add_vertex(checks::SimpleMesh::Point(0, 0, 0));
  std::vector<int> uv_face;  // uv mesh face -> obj triangle
  std::size_t clockwise = 0;
  for (std::size_t i = 0; i < obj.ft.size(); ++i) {
    auto c = obj.ft[i];
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;  // no mesh face: no area
    if (uv_signed_area(vt, c) < 0.0) {
      std::swap(c[1], c[2]);
      ++clockwise;
    }
    auto fh =
        uv.add_face(checks::SimpleMesh::VertexHandle(c[0]), checks::SimpleMesh::VertexHandle(c[1]),
                    checks::SimpleMesh::VertexHandle(c[2]));
    REQUIRE(fh.is_valid());  // the UV corners form a manifold
    uv_face.push_back(int(i));
  }
  std::vector<int> comp(uv.n_faces(), -1);
  int charts = 0;
  for (auto f0 : uv.faces()) {
    if (comp[f0.idx()] >= 0) continue;
    std::vector<int> members, stack{f0.idx()};
    comp[f0.idx()] = charts;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      members.push_back(f);
      for (auto g : uv.ff_range(checks::SimpleMesh::FaceHandle(f)))
        if (comp[g.idx()] < 0) comp[g.idx()] = charts, stack.push_back(g.idx());
    }
    CAPTURE(charts);
    REQUIRE(checks::is_disk(uv, members));
    ++charts;
  }
  CHECK(charts >= 1);
  // Tutte on a circle never flips a triangle, and never makes one of zero area unless the
  // triangle has no area in 3D.
  std::size_t zero = 0;
  for (int i : uv_face) {
    const auto& f = obj.f[i];
    const double area3 = ((obj.v[f[1]] - obj.v[f[0]]) % (obj.v[f[2]] - obj.v[f[0]])).norm();
    zero += uv_signed_area(vt, obj.ft[i]) == 0.0 && area3 > 0.0 ? 1 : 0;
  }
  CHECK(clockwise == (reorient ? 0 : reoriented));
  CHECK(zero == 0);
  // No two UV triangles cover the same texel (diskify-eval's raster at 1024).
  const diskify::Metrics m = diskify::evaluate(soup, diskify::read_uv_obj(out));
  CHECK(m.overlap == 0.0);
  return charts;
}

void check_segment_output(const std::string& input) {
  const fs::path dir = scratch_dir(fs::path(input).stem().string());
  check_uv_output(input, dir, DISKIFY_SEGMENT_TOOL);
  const ObjUv obj = parse_obj((dir / "out.obj").string());
  // Region ids: one line per output face.
  std::ifstream ids((dir / "out.regions.txt").string());
  std::size_t lines = 0;
  for (std::string line; std::getline(ids, line);) ++lines;
  CHECK(lines == obj.f.size());
  CHECK(fs::exists(dir / "out.regions.ply"));
  CHECK(fs::exists(dir / "out.json"));
  // The split rounds went on until every chart was within the distortion bound.
  const std::string report = slurp((dir / "out.json").string());
  CHECK(report.find("\"remaining_distorted\": 0,") != std::string::npos);
}

/// diskify-cut: one chart (disk) per connected component of the repaired mesh, and a polyline
/// file whose `l` lines name existing vertices.
void check_cut_output(const std::string& input) {
  const fs::path dir = scratch_dir("cut-" + fs::path(input).stem().string());
  const int charts = check_uv_output(input, dir, DISKIFY_CUT_TOOL);
  const diskify::RepairResult r = diskify::repair(diskify::read_soup(input));
  std::size_t components = 0;
  {
    std::vector<int> seen(r.mesh.n_faces(), 0);
    for (auto f0 : r.mesh.faces()) {
      if (seen[f0.idx()]) continue;
      ++components;
      std::vector<diskify::Mesh::FaceHandle> stack{f0};
      seen[f0.idx()] = 1;
      while (!stack.empty()) {
        auto f = stack.back();
        stack.pop_back();
        for (auto g : r.mesh.ff_range(f))
          if (!seen[g.idx()]) seen[g.idx()] = 1, stack.push_back(g);
      }
    }
  }
  CHECK(charts == int(components));
  std::ifstream lines((dir / "out.cut.obj").string());
  REQUIRE(lines.good());
  std::size_t nv = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("v ", 0) == 0) ++nv;
    if (line.rfind("l ", 0) == 0) {
      std::istringstream ls(line.substr(2));
      std::size_t a = 0, b = 0;
      ls >> a >> b;
      CHECK(a >= 1);
      CHECK(a <= nv);
      CHECK(b >= 1);
      CHECK(b <= nv);
    }
  }
  CHECK(fs::exists(dir / "out.json"));
}

}  // namespace

TEST_CASE("diskify-segment: bundled mesh, outputs checked") {
  check_segment_output(std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj");
}

TEST_CASE("diskify-cut: bundled mesh, outputs checked") {
  check_cut_output(std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj");
}

TEST_CASE("diskify-cut: same seed gives byte-identical files") {
  const std::string in = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  const fs::path dir = scratch_dir("cut-determinism");
  for (const char* name : {"a", "b"}) {
    REQUIRE(run_tool("'" + in + "' -q --seed 4 -o '" + (dir / name).string() + ".obj'",
                     DISKIFY_CUT_TOOL) == 0);
  }
  CHECK(slurp((dir / "a.obj").string()) == slurp((dir / "b.obj").string()));
  CHECK(slurp((dir / "a.cut.obj").string()) == slurp((dir / "b.cut.obj").string()));
}

TEST_CASE("diskify-segment: same seed gives byte-identical files") {
  const std::string in = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  const fs::path dir = scratch_dir("determinism");
  for (const char* name : {"a", "b"}) {
    REQUIRE(run_tool("'" + in + "' -q --samples 20 --seed 9 -o '" + (dir / name).string() +
                     ".obj' --report '" + (dir / name).string() + ".json'") == 0);
  }
  CHECK(slurp((dir / "a.obj").string()) == slurp((dir / "b.obj").string()));
  CHECK(slurp((dir / "a.regions.txt").string()) == slurp((dir / "b.regions.txt").string()));
  CHECK(slurp((dir / "a.regions.ply").string()) == slurp((dir / "b.regions.ply").string()));
}

TEST_CASE("diskify-segment: huge pages by default, off on request, the same bytes either way") {
  const std::string in = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  const fs::path dir = scratch_dir("huge-pages");
  const std::string env[] = {"env -u GLIBC_TUNABLES ",
                             "env -u GLIBC_TUNABLES DISKIFY_HUGE_PAGES=0 "};
  for (int i = 0; i < 2; ++i) {
    const std::string base = (dir / (i == 0 ? "on" : "off")).string();
    REQUIRE(run_tool("'" + in + "' -q -o '" + base + ".obj' --report '" + base + ".json'",
                     (env[i] + DISKIFY_SEGMENT_TOOL).c_str()) == 0);
  }
  CHECK(slurp((dir / "on.obj").string()) == slurp((dir / "off.obj").string()));
  CHECK(slurp((dir / "on.regions.txt").string()) == slurp((dir / "off.regions.txt").string()));
  const std::string on = slurp((dir / "on.json").string()),
                    off = slurp((dir / "off.json").string());
#if defined(__linux__) && defined(__GLIBC__)
  // The tool re-executes /proc/self/exe; where that cannot be (no /proc) it runs as is.
  if (fs::exists("/proc/self/exe")) CHECK(on.find("\"huge_pages\": true") != std::string::npos);
#endif
  CHECK(off.find("\"huge_pages\": false") != std::string::npos);
}

TEST_CASE("diskify-segment: bad input gives an error and no output file") {
  const fs::path dir = scratch_dir("bad");
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream((dir / name).string()) << text;
    return (dir / name).string();
  };
  const std::string cases[] = {
      (dir / "missing.obj").string(),
      write("empty.obj", ""),
      write("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
      write("inf.off", "OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n"),
      write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n"),
      write("nofaces.obj", "v 0 0 0\nv 1 0 0\n"),
      write("truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n"),
      write("text.stl", "this is not a mesh\n"),
      write("unknown.xyz", "1 2 3\n"),
  };
  for (const auto& in : cases) {
    for (const char* tool : {DISKIFY_SEGMENT_TOOL, DISKIFY_CUT_TOOL}) {
      CAPTURE(in);
      CAPTURE(std::string(tool));
      const std::string out = (dir / "out.obj").string();
      CHECK(run_tool("'" + in + "' -q -o '" + out + "'", tool) != 0);
      CHECK_FALSE(fs::exists(out));
      CHECK_FALSE(fs::exists(dir / "out.json"));
      CHECK_FALSE(fs::exists(dir / "out.cut.obj"));
    }
  }
  const std::string spot = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  // NaN passes CLI11's Range checks (every comparison with it is false): the floating-point
  // options refuse it themselves, before anything runs (--padding nan was a silent grid
  // fallback, --elevation nan wrote the meshes before the render failed).
  const std::string render = "--render '" + (dir / "opt.png").string() + "'";
  for (const std::string& opt :
       {std::string("--refine-samples 1"), std::string("--refine-samples 0"),
        std::string("--samples 0"), std::string("--samples -4"), std::string("--samples many"),
        std::string("--metric euclid"), std::string("--padding nan"), std::string("--padding -1"),
        std::string("--small-chart nan"), std::string("--slim-tolerance nan"),
        std::string("--slim-cg-tolerance nan"), "--elevation nan " + render}) {
    CAPTURE(opt);
    const std::string out = (dir / "opt.obj").string();
    CHECK(run_tool("'" + spot + "' -q -o '" + out + "' " + opt) != 0);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(dir / "opt.png"));
  }
  // No temporary files are left behind either.
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().string().find(".tmp") == std::string::npos);
}

TEST_CASE("diskify-segment and diskify-cut: a triangle soup with mixed winding") {
  // A double torus with half of its faces reversed, as an OBJ: both tools, with and without
  // --reorient. The charts are those of the double torus itself (the cut: one disk).
  const fs::path dir = scratch_dir("soup");
  const std::string path = (dir / "soup.obj").string();
  const diskify::Soup original = fixtures::double_torus();
  const diskify::Soup soup = fixtures::misoriented(original, 0.5, 11);
  {
    std::ofstream out(path);
    out.precision(17);
    for (const auto& p : soup.points) out << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    for (std::size_t f = 0; f < soup.n_faces(); ++f) {
      out << 'f';
      for (int k = 0; k < soup.degree(f); ++k) out << ' ' << soup.face(f)[k] + 1;
      out << '\n';
    }
  }
  const diskify::RepairReport rep = diskify::repair(diskify::read_soup(path)).report;
  REQUIRE(rep.reoriented_faces > soup.n_faces() / 4);
  CHECK(rep.nonorientable_edges == 0);
  CHECK(rep.components == 1);
  for (const char* options : {"", "--reorient"}) {
    CAPTURE(options);
    CHECK(check_uv_output(path, dir, DISKIFY_CUT_TOOL, options) == 1);
    check_uv_output(path, dir, DISKIFY_SEGMENT_TOOL, options);
  }
  // Truck (64 misoriented edges), if the shared meshes are there.
  const std::vector<std::string> files = checks::shared_mesh_files();
  for (const std::string& f : files)
    if (fs::path(f).filename() == "truck.obj")
      for (const char* tool : {DISKIFY_SEGMENT_TOOL, DISKIFY_CUT_TOOL})
        check_uv_output(f, dir, tool, "--reorient");
}

TEST_CASE("diskify-segment and diskify-cut: every shared mesh") {
  const std::vector<std::string> files = checks::shared_mesh_files();
  if (files.empty()) {
    MESSAGE("DISKIFY_SHARED_MESHES not set: skipping the shared-mesh sweep");
    return;
  }
  int meshes = 0;
  for (const std::string& path : files) {
    CAPTURE(path);
    check_segment_output(path);
    check_cut_output(path);
    ++meshes;
  }
  CHECK(meshes >= 20);
}
