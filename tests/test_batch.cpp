// diskify-batch: isolation of failures, resumption, sharding and the time limit.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

int run_batch(const std::string& args) {
  const std::string cmd = std::string(DISKIFY_BATCH_TOOL) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::size_t count(const std::vector<std::string>& v, const std::string& needle) {
  std::size_t n = 0;
  for (const auto& l : v) n += l.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("diskify-batch-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("diskify-batch: a broken mesh is recorded and the batch goes on; resume skips done") {
  const fs::path in = fresh_dir("in"), out = fresh_dir("out");
  const std::string spot = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  fs::copy_file(spot, in / "a.obj");
  fs::copy_file(spot, in / "c.obj");
  std::ofstream(in / "b.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n";  // truncated
  // Exit status 3: some meshes failed, the batch itself ran.
  CHECK(run_batch("'" + in.string() + "' -o '" + out.string() + "' -j 2 -q") == 3);
  auto results = lines(out / "batch.jsonl");
  CHECK(results.size() == 3);
  CHECK(count(results, "\"status\":\"ok\"") == 2);
  CHECK(count(results, "\"status\":\"failed\"") == 1);
  CHECK(count(results, "b.off") == 1);
  CHECK(fs::exists(out / "a.obj"));
  CHECK(fs::exists(out / "c.obj"));
  CHECK_FALSE(fs::exists(out / "b.obj"));
  CHECK_FALSE(fs::exists(out / "b.json"));
  // Rerun: the two done meshes are skipped, only the broken one runs again.
  CHECK(run_batch("'" + in.string() + "' -o '" + out.string() + "' -q") == 3);
  results = lines(out / "batch.jsonl");
  CHECK(results.size() == 4);
  CHECK(count(results, "b.off") == 2);
}

TEST_CASE("diskify-batch: shards split the inputs exactly once") {
  const fs::path in = fresh_dir("shard-in");
  const std::string spot = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  for (const char* n : {"m0.obj", "m1.obj", "m2.obj", "m3.obj", "m4.obj"})
    fs::copy_file(spot, in / n);
  std::set<std::string> seen;
  std::size_t total = 0;
  for (int i = 0; i < 2; ++i) {
    const fs::path out = fresh_dir("shard-out-" + std::to_string(i));
    CHECK(run_batch("'" + in.string() + "' -o '" + out.string() + "' -q --shard " +
                    std::to_string(i) + "/2") == 0);
    for (const auto& l : lines(out / "batch.jsonl")) {
      ++total;
      const auto at = l.find("\"name\":\"");
      REQUIRE(at != std::string::npos);
      seen.insert(l.substr(at + 8, 2));
    }
  }
  CHECK(total == 5);
  CHECK(seen == std::set<std::string>{"m0", "m1", "m2", "m3", "m4"});
  CHECK(run_batch("'" + in.string() + "' -o '" + fresh_dir("bad").string() + "' --shard 2/2") != 0);
}

TEST_CASE("diskify-batch: a mesh over the time limit is killed and recorded") {
  const fs::path out = fresh_dir("timeout");
  const std::string spot = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  // No process can start, read, segment and write a mesh in a microsecond.
  CHECK(run_batch("'" + spot + "' -o '" + out.string() + "' -q --timeout 0.000001") == 3);
  const auto results = lines(out / "batch.jsonl");
  REQUIRE(results.size() == 1);
  CHECK(count(results, "\"status\":\"timeout\"") == 1);
  CHECK_FALSE(fs::exists(out / "spot.json"));
  for (const auto& e : fs::directory_iterator(out))
    CHECK(e.path().string().find(".tmp-") == std::string::npos);
}

TEST_CASE("diskify-bench: a preset run produces a table with the expected rows") {
  const fs::path out = fresh_dir("bench");
  const std::string spot = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  const std::string cmd = std::string(DISKIFY_BENCH_TOOL) + " '" + spot +
                          "' --runs 1 --presets voronoi,disks-geodesic,cut-geodesic --methods "
                          "tutte,mvc --table '" +
                          (out / "t.md").string() + "' --csv '" + (out / "t.csv").string() +
                          "' >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto table = lines(out / "t.md");
  // Two sections (all inputs, non-disk inputs), each with 3 presets x 2 methods rows.
  for (const char* preset : {"voronoi", "disks-geodesic", "cut-geodesic"})
    for (const char* method : {"tutte", "mvc"})
      CHECK(count(table, std::string("| ") + method + " | " + preset + " |") == 2);
  CHECK(count(table, "### All inputs") == 1);
  CHECK(count(table, "### Inputs that are not disks") == 1);
  // spot is a closed sphere: disks and cuts never fail on it.
  CHECK(count(table, "| tutte | disks-geodesic |") == 2);
  for (const auto& l : table)
    if (l.find("disks-geodesic") != std::string::npos ||
        l.find("cut-geodesic") != std::string::npos)
      CHECK(l.find("| 0.0% |") != std::string::npos);
  CHECK(lines(out / "t.csv").size() == 1 + 6);
}
