// diskify-batch: isolation of failures, resumption, sharding and the time limit.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "gallery.hpp"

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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Undoes url_escape's %XX.
std::string url_unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  return out;
}

/// The src="..." values of the page's images.
std::vector<std::string> image_sources(const std::string& html) {
  std::vector<std::string> out;
  const std::regex src("<img src=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1].str());
  return out;
}

std::size_t occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("gallery_html: sorted cards, escaped names and errors, pictures only where they exist") {
  tools::GalleryEntry ok, bad;
  ok.name = "zebra <b>";
  ok.input = "in/zebra <b>.obj";
  ok.status = "ok";
  ok.seconds = 1.5;
  ok.report = nlohmann::json::parse(
      R"({"mesh":{"faces":12},"parameterization":{"charts":3},"packing":{"utilization":0.5},)"
      R"("metrics":{"area_discrepancy":0.25,"angle_discrepancy":0.125,"flipped":0,"overlap":null}})");
  ok.layout = "zebra <b>.layout.png";
  ok.checker = "zebra <b>.checker.png";
  bad.name = "apple";
  bad.status = "failed";
  bad.detail = "diskify-segment: error: in/apple.off: line 3: \"x\" & <y> expected";
  const std::string html = tools::gallery_html({ok, bad}, "T & <T>");
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(html.find("<script") == std::string::npos);
  CHECK(html.find("<title>T &amp; &lt;T&gt;</title>") != std::string::npos);
  CHECK(html.find("2 meshes: 1 ok, 1 failed.") != std::string::npos);
  // Sorted by name: apple's card before zebra's.
  const auto apple = html.find("<h2>apple</h2>"), zebra = html.find("<h2>zebra &lt;b&gt;</h2>");
  REQUIRE(apple != std::string::npos);
  REQUIRE(zebra != std::string::npos);
  CHECK(apple < zebra);
  // The error text, escaped, in the failure list and on the card; never raw.
  const std::string error =
      "diskify-segment: error: in/apple.off: line 3: &quot;x&quot; &amp; &lt;y&gt; expected";
  CHECK(occurrences(html, error) == 2);
  CHECK(html.find("<y>") == std::string::npos);
  CHECK(html.find("<b>") == std::string::npos);
  // Metrics of the report: known ones shown, null ones left out.
  CHECK(html.find("<th>faces</th><td>12</td>") != std::string::npos);
  CHECK(html.find("<th>charts</th><td>3</td>") != std::string::npos);
  CHECK(html.find("<th>area discrepancy</th><td>0.25</td>") != std::string::npos);
  CHECK(html.find("<th>utilization</th><td>50.0%</td>") != std::string::npos);
  CHECK(html.find("<th>seconds</th><td>1.50</td>") != std::string::npos);
  CHECK(html.find("<th>overlap</th>") == std::string::npos);
  // Two pictures, percent-encoded links; the missing one and the failed mesh's say so.
  CHECK(image_sources(html) ==
        std::vector<std::string>{"zebra%20%3Cb%3E.layout.png", "zebra%20%3Cb%3E.checker.png"});
  CHECK(occurrences(html, "no picture") == 4);
}

TEST_CASE("diskify-batch --gallery: pictures per mesh and an index.html listing the failure") {
  const fs::path in = fresh_dir("gallery-in"), out = fresh_dir("gallery-out");
  const std::string spot = std::string(DISKIFY_SOURCE_DIR) + "/data/spot.obj";
  fs::copy_file(spot, in / "spot.obj");
  // A cube whose name needs escaping in HTML and in links.
  std::ofstream(in / "cube & <co>.obj")
      << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  std::ofstream(in / "broken.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n";  // truncated
  const std::string args = "'" + in.string() + "' -o '" + out.string() + "' --gallery -q";
  CHECK(run_batch(args + " -j 2") == 3);
  for (const char* name : {"spot", "cube & <co>"})
    for (const char* picture : {".layout.png", ".regions.png", ".checker.png"}) {
      CAPTURE(name);
      CAPTURE(picture);
      const fs::path p = out / (std::string(name) + picture);
      REQUIRE(fs::exists(p));
      CHECK(slurp(p).compare(1, 3, "PNG") == 0);
    }
  CHECK_FALSE(fs::exists(out / "broken.layout.png"));
  // The reports have the metrics and list the pictures.
  const std::string report = slurp(out / "spot.json");
  CHECK(report.find("\"metrics\"") != std::string::npos);
  CHECK(report.find("spot.checker.png") != std::string::npos);

  auto check_page = [&] {
    REQUIRE(fs::exists(out / "index.html"));
    const std::string html = slurp(out / "index.html");
    const auto sources = image_sources(html);
    CHECK(sources.size() == 6);
    for (const auto& s : sources) {
      CAPTURE(s);
      CHECK(s.find('/') == std::string::npos);  // relative, next to the page
      CHECK(fs::exists(out / url_unescape(s)));
    }
    CHECK(html.find("3 meshes: 2 ok, 1 failed.") != std::string::npos);
    CHECK(html.find("<h2>cube &amp; &lt;co&gt;</h2>") != std::string::npos);
    CHECK(html.find("<co>") == std::string::npos);
    // The failure with its error text, as batch.jsonl records it.
    const auto records = lines(out / "batch.jsonl");
    std::string detail;
    for (const auto& l : records)
      if (l.find("broken.off") != std::string::npos)
        detail = nlohmann::json::parse(l)["detail"].get<std::string>();
    CHECK(detail.find("error") != std::string::npos);
    CHECK(html.find(tools::html_escape(detail)) != std::string::npos);
    // Cards sorted by name.
    const auto b = html.find("<h2>broken</h2>"), c = html.find("<h2>cube"),
               s = html.find("<h2>spot</h2>");
    CHECK(b < c);
    CHECK(c < s);
    CHECK(s != std::string::npos);
  };
  check_page();
  // The gallery names the pictures: the same options through --tool-args are refused up front.
  CHECK(run_batch(args + " --tool-args=--picture-size --tool-args=64") == 1);
  CHECK(lines(out / "batch.jsonl").size() == 3);
  // Resume: only the broken mesh runs again; the page still shows all three.
  fs::remove(out / "index.html");
  CHECK(run_batch(args) == 3);
  CHECK(lines(out / "batch.jsonl").size() == 4);
  check_page();
}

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
