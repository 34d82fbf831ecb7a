// The inputs the fuzzers found (tests/data/fuzz/TARGET/), replayed through the fuzzers' own
// checks (fuzz/fuzz_checks.hpp), and hostile headers that declare billions of elements, read
// under an address-space limit.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "fuzz_checks.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("diskify-fuzz-tests-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

/// Runs diskify-segment on `input` with at most 1 GiB of address space and a 60 s guard against
/// hangs; returns its exit status and puts its stderr in `err`. (AddressSanitizer reserves far
/// more address space than that up front, so a sanitized build caps each allocation at 1 GiB
/// instead, and a refused allocation is an error, not a crash.)
int run_limited(const fs::path& input, const fs::path& dir, std::string& err) {
  const fs::path err_file = dir / (input.filename().string() + ".err");
  const std::string limit =
      kAddressSanitizer
          ? "export ASAN_OPTIONS=\"$ASAN_OPTIONS:max_allocation_size_mb=1024:allocator_may_return_"
            "null=1\"; "
          : "ulimit -v 1048576; ";
  const std::string cmd = limit + "exec timeout 60 '" + std::string(DISKIFY_SEGMENT_TOOL) + "' '" +
                          input.string() + "' -q -o '" + (dir / "out.obj").string() + "' 2> '" +
                          err_file.string() + "' > /dev/null";
  const int status = std::system(cmd.c_str());
  err = slurp(err_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string le32(std::uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[std::size_t(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}

std::string floats_le(std::initializer_list<float> values) {
  std::string s;
  for (float f : values) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    s += le32(u);
  }
  return s;
}

}  // namespace

TEST_CASE("fuzz regressions: every input the fuzzers found keeps their checks") {
  const fs::path root = fs::path(DISKIFY_SOURCE_DIR) / "tests" / "data" / "fuzz";
  const fs::path scratch = scratch_dir("replay") / "out.obj";
  std::size_t inputs = 0;
  for (const char* target : {"obj", "off", "ply", "stl", "pipeline"}) {
    if (!fs::is_directory(root / target)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(root / target))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      CAPTURE(f.string());
      const std::string bytes = slurp(f);
      std::string broken =
          std::string(target) == "pipeline"
              ? diskify_fuzz::check_pipeline(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                             bytes.size(), scratch.string())
              : diskify_fuzz::check_reader(bytes, target);
      if (std::string(target) == "obj" && broken.empty())
        broken = diskify_fuzz::check_uv_reader(bytes);
      CHECK(broken == "");
      ++inputs;
    }
  }
  CHECK(inputs > 0);
}

TEST_CASE("readers: headers that declare billions of elements fail fast, allocating nothing") {
  const fs::path dir = scratch_dir("hostile");
  const std::string ascii_ply =
      "ply\nformat ascii 1.0\nelement vertex NV\nproperty float x\nproperty float y\n"
      "property float z\nelement face NF\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string binary_ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex NV\nproperty float x\n"
      "property float y\nproperty float z\nelement face NF\n"
      "property list uint int vertex_indices\nend_header\n";
  auto header = [](std::string h, const std::string& nv, const std::string& nf) {
    h.replace(h.find("NV"), 2, nv);
    h.replace(h.find("NF"), 2, nf);
    return h;
  };
  const std::string triangle = "0 0 0\n1 0 0\n0 1 0\n";
  const std::string points = floats_le({0, 0, 0, 1, 0, 0, 0, 1, 0});
  auto face = [](std::uint32_t n) { return le32(n) + le32(0) + le32(1) + le32(2); };
  struct Case {
    const char* name;
    std::string bytes;
    const char* error;
  };
  const std::vector<Case> cases = {
      {"vertices.off", "OFF\n4000000000 1 0\n0 0 0\n", "OFF counts 4000000000 1 exceed"},
      {"faces.off", "OFF\n3 2000000000 0\n" + triangle + "3 0 1 2\n",
       "truncated OFF file: header declares 3 vertices and 2000000000 faces"},
      {"corners.off", "OFF\n3 1 0\n" + triangle + "4000000000 0 1 2\n",
       "face 0 (line 6) declares 4000000000 corners but lists 3"},
      {"vertices-ascii.ply", header(ascii_ply, "4000000000", "1") + triangle + "3 0 1 2\n",
       "truncated PLY file: header declares 4000000000 vertices"},
      {"vertices-2e19-ascii.ply",
       header(ascii_ply, "18446744073709551615", "1") + triangle + "3 0 1 2\n",
       "truncated PLY file: header declares 18446744073709551615 vertices"},
      {"faces-ascii.ply", header(ascii_ply, "3", "4000000000") + triangle + "3 0 1 2\n",
       "header declares 3 vertices and 4000000000 faces, read 3 vertices and 1 faces"},
      {"corners-ascii.ply", header(ascii_ply, "3", "1") + triangle + "4000000000 0 1 2\n",
       "truncated PLY file"},
      {"negative-corners-ascii.ply", header(ascii_ply, "3", "1") + triangle + "-1 0 1 2\n",
       "line 13: a list of -1 items"},
      {"vertices-binary.ply", header(binary_ply, "4000000000", "1") + points + face(3),
       "the binary body ends in element 'vertex' 4 of 4000000000"},
      {"faces-binary.ply", header(binary_ply, "3", "4000000000") + points + face(3),
       "the binary body ends in element 'face' 1 of 4000000000"},
      {"corners-binary.ply", header(binary_ply, "3", "1") + points + face(4000000000u),
       "the binary body ends in element 'face' 0 of 1"},
      {"triangles.stl",
       std::string(80, ' ') + le32(4000000000u) + floats_le({0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0}) +
           std::string(2, '\0'),
       "header declares 4000000000 facets (200000000084 bytes) but the file has 134 bytes"},
      {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 1099511627776\n",
       "face 0 (line 4) has a vertex index out of range"},
      {"relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1099511627776 1 2\n",
       "relative index -1099511627776"},
  };
  for (const Case& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    const fs::path input = dir / c.name;
    std::ofstream(input, std::ios::binary) << c.bytes;
    // Each reader, in this process.
    try {
      (void)diskify::read_soup(input.string());
      FAIL("read");
    } catch (const diskify::Error& e) {
      CHECK(std::string(e.what()).find(c.error) != std::string::npos);
      CHECK(diskify_fuzz::check_error_message(e, input.string()) == "");
    }
    // And the tool, in a process that cannot allocate for the declared counts.
    std::string err;
    CHECK(run_limited(input, dir, err) == 1);
    CHECK(err.find(std::string("error: ") + input.string() + ": ") != std::string::npos);
    CHECK(err.find(c.error) != std::string::npos);
    CHECK(err.find("bad_alloc") == std::string::npos);
  }
  // Declared counts that cost nothing to honour: an element without properties, read in O(1).
  const fs::path empty_records = dir / "empty-records.ply";
  std::ofstream(empty_records, std::ios::binary)
      << "ply\nformat ascii 1.0\nelement nothing 18446744073709551615\n" +
             header(ascii_ply, "3", "1").substr(std::string("ply\nformat ascii 1.0\n").size()) +
             triangle + "3 0 1 2\n";
  CHECK(diskify::read_soup(empty_records.string()).n_faces() == 1);
  std::string err;
  CHECK(run_limited(empty_records, dir, err) == 0);
}

TEST_CASE("make_atlas: a mesh at 2^400 or 2^-400 gets the atlas of the same mesh at unit scale") {
  // fuzz_pipeline: a double PLY at 1e300 failed ("non-finite boundary length"); at 1e-300 every
  // face was degenerate. Both now compute on the mesh scaled into [1, 2) by a power of two, which
  // is exact: the torus at 2^400, at 2^-400 and at 1/2 (largest coordinate 1.35, not scaled)
  // give the same atlas.
  const diskify::Soup torus = fixtures::torus(12, 6);
  auto scaled = [&](double s) {
    diskify::Soup out = torus;
    for (auto& p : out.points) p *= s;
    return out;
  };
  for (const auto pipeline : {diskify::Pipeline::segment, diskify::Pipeline::cut}) {
    CAPTURE(diskify::to_string(pipeline));
    diskify::AtlasOptions options;
    options.pipeline = pipeline;
    const diskify::Soup half = scaled(0.5), huge = scaled(0x1p400), tiny = scaled(0x1p-400);
    diskify::AtlasResult at_half, at_huge, at_tiny;
    diskify::make_atlas(half, options, at_half);
    diskify::make_atlas(huge, options, at_huge);
    diskify::make_atlas(tiny, options, at_tiny);
    const diskify::UvMesh a = diskify::atlas_uv_mesh(half, at_half);
    const diskify::UvMesh b = diskify::atlas_uv_mesh(huge, at_huge);
    const diskify::UvMesh c = diskify::atlas_uv_mesh(tiny, at_tiny);
    REQUIRE(!a.uvs.empty());
    CHECK(b.uvs == a.uvs);
    CHECK(c.uvs == a.uvs);
    CHECK(b.uv_triangles == a.uv_triangles);
    CHECK(c.uv_triangles == a.uv_triangles);
    CHECK(at_huge.repaired.report.degenerate_faces == 0);
    CHECK(at_tiny.repaired.report.degenerate_faces == 0);
    CHECK(at_tiny.segmentation.regions == at_half.segmentation.regions);
    // Given back in the input's units: the mesh, lengths, areas, the packing scale.
    const auto& mesh = at_huge.repaired.mesh;
    const auto origin = diskify::vertex_origin(const_cast<diskify::Mesh&>(mesh));
    bool same_points = true;
    for (auto v : mesh.vertices())
      same_points = same_points && mesh.point(v) == huge.points[std::size_t(origin[v])];
    CHECK(same_points);
    CHECK(at_huge.cut.area == at_half.cut.area * 0x1p802);
    CHECK(at_huge.cut.graph.cut_length == at_half.cut.graph.cut_length * 0x1p401);
    CHECK(at_tiny.packing.scale == at_half.packing.scale * 0x1p399);
    CHECK(diskify_fuzz::check_atlas(at_huge) == "");
  }
}
