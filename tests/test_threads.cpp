// Threads: the library may be called from several threads at once (the Python module releases
// the GIL). Reading a PLY and repairing swap the buffers of the process-global std::cerr /
// std::clog to silence OpenMesh; unsynchronised, one thread restores another's destroyed buffer.

#include <doctest/doctest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/io.hpp"
#include "diskify/repair.hpp"
#include "fixtures.hpp"

namespace {

/// An ascii PLY of the soup with an extra vertex property, which OpenMesh's reader warns about
/// (so its diagnostics go through the captured streams).
std::string ply_text(const diskify::Soup& soup) {
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(soup.n_vertices()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar "
                  "quality\nelement face " +
                  std::to_string(soup.n_faces()) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : soup.points)
    s += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + " 7\n";
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    s += std::to_string(soup.degree(f));
    for (int k = 0; k < soup.degree(f); ++k) s += " " + std::to_string(soup.face(f)[k]);
    s += "\n";
  }
  return s;
}

}  // namespace

TEST_CASE("threads: reading, repairing and unwrapping in several threads at once") {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("diskify-threads-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string ply = (dir / "torus.ply").string();
  std::ofstream(ply) << ply_text(fixtures::torus(16, 8));
  const diskify::Soup fin = fixtures::fin();  // a non-manifold edge: repair splits it

  diskify::AtlasResult reference;
  diskify::make_atlas(diskify::read_soup(ply), {}, reference);
  const std::size_t charts = reference.parameterization.charts;

  std::streambuf* const cerr_before = std::cerr.rdbuf();
  std::streambuf* const clog_before = std::clog.rdbuf();
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 25; ++i) {
        const diskify::Soup soup = diskify::read_soup(ply);
        diskify::AtlasResult result;
        diskify::make_atlas(soup, {}, result);
        if (result.parameterization.charts != charts) ++failures;
        if (diskify::repair(fin).report.nonmanifold_edges != 1) ++failures;
      }
    });
  for (auto& t : threads) t.join();
  CHECK(failures == 0);
  // Every swap was undone in order: the streams write where they wrote before.
  CHECK(std::cerr.rdbuf() == cerr_before);
  CHECK(std::clog.rdbuf() == clog_before);
  std::filesystem::remove_all(dir);
}
