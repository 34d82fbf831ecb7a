// diskify-batch: isolation of failures, resumption, sharding and the time limit.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "diskify/io.hpp"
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

/// A closed torus of n x m vertices (2 n m triangles) as OBJ; returns the face count.
std::size_t write_torus(const fs::path& path, int n, int m) {
  std::ofstream out(path);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2.0 * M_PI * i / n, v = 2.0 * M_PI * j / m;
      out << "v " << (2.0 + std::cos(v)) * std::cos(u) << " " << (2.0 + std::cos(v)) * std::sin(u)
          << " " << std::sin(v) << "\n";
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j + 1, b = (i + 1) % n * m + j + 1,
                c = (i + 1) % n * m + (j + 1) % m + 1, d = i * m + (j + 1) % m + 1;
      out << "f " << a << " " << b << " " << c << "\nf " << a << " " << c << " " << d << "\n";
    }
  return std::size_t(2 * n * m);
}

/// The batch.jsonl rows that parse, and how many lines did not.
std::vector<nlohmann::json> rows(const fs::path& ledger, std::size_t* broken = nullptr) {
  std::vector<nlohmann::json> out;
  if (broken) *broken = 0;
  for (const auto& l : lines(ledger)) {
    auto j = nlohmann::json::parse(l, nullptr, /*allow_exceptions=*/false);
    if (j.is_object())
      out.push_back(std::move(j));
    else if (broken)
      ++*broken;
  }
  return out;
}

/// The processes whose parent is `parent` (from /proc), zombies left out.
std::vector<pid_t> live_children(pid_t parent) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat;
    std::getline(in, stat);
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && state != 'Z') out.push_back(pid_t(std::stol(name)));
  }
  return out;
}

/// Every final (not temporary) file of a folder with its size and modification time.
std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> final_files(
    const fs::path& dir) {
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp-") == std::string::npos) out[n] = {fs::file_size(e), fs::last_write_time(e)};
  }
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

TEST_CASE("diskify-batch: a done mesh without a row gets one from its report; a partial row ends") {
  const fs::path in = fresh_dir("ledger-in"), out = fresh_dir("ledger-out");
  for (const char* n : {"a", "b", "c"}) write_torus(in / (std::string(n) + ".obj"), 12, 8);
  const std::string args = "'" + in.string() + "' -o '" + out.string() + "' -q";
  REQUIRE(run_batch(args) == 0);
  const auto first = lines(out / "batch.jsonl");
  REQUIRE(first.size() == 3);
  // What a batch killed at the worst instants leaves: b's worker finished but its row was never
  // written; the batch died in the middle of c's row; a's worker had been killed while writing
  // its OBJ (its report is from an earlier run, its temporary is left).
  {
    std::ofstream ledger(out / "batch.jsonl", std::ios::trunc);
    for (const auto& l : first)
      if (l.find("\"name\":\"a\"") != std::string::npos) ledger << l << "\n";
    for (const auto& l : first)
      if (l.find("\"name\":\"c\"") != std::string::npos) ledger << l.substr(0, l.size() / 2);
  }
  fs::rename(out / "a.obj", out / "a.obj.tmp-99999999");
  const auto b_time = fs::last_write_time(out / "b.obj"),
             c_time = fs::last_write_time(out / "c.obj");
  CHECK(run_batch(args) == 0);
  std::size_t broken = 0;
  const auto after = rows(out / "batch.jsonl", &broken);
  CHECK(broken == 1);  // c's half row, on a line of its own
  std::map<std::string, std::vector<nlohmann::json>> by_name;
  for (const auto& r : after) by_name[r["name"].get<std::string>()].push_back(r);
  REQUIRE(by_name.size() == 3);
  // a: its old row, and the rerun's (its report named an OBJ that did not exist).
  REQUIRE(by_name["a"].size() == 2);
  CHECK(by_name["a"][1]["status"] == "ok");
  CHECK(by_name["a"][1]["recovered"] == false);
  CHECK(fs::exists(out / "a.obj"));
  CHECK_FALSE(fs::exists(out / "a.obj.tmp-99999999"));
  // b and c were not rerun: their rows come from their reports.
  for (const char* n : {"b", "c"}) {
    CAPTURE(n);
    REQUIRE(by_name[n].size() == 1);
    CHECK(by_name[n][0]["status"] == "ok");
    CHECK(by_name[n][0]["recovered"] == true);
    CHECK(by_name[n][0]["input"] == (in / (std::string(n) + ".obj")).string());
    CHECK(by_name[n][0]["seconds"].get<double>() > 0.0);
  }
  CHECK(fs::last_write_time(out / "b.obj") == b_time);
  CHECK(fs::last_write_time(out / "c.obj") == c_time);
  // Everything is recorded now: another rerun adds nothing.
  const std::size_t n_lines = lines(out / "batch.jsonl").size();
  CHECK(run_batch(args) == 0);
  CHECK(lines(out / "batch.jsonl").size() == n_lines);
}

TEST_CASE(
    "diskify-batch: SIGKILL mid-run; no worker writes after it, the rerun records each once") {
  const fs::path in = fresh_dir("kill-in"), out = fresh_dir("kill-out");
  const int n = 40;
  std::map<std::string, std::size_t> faces;
  for (int k = 0; k < n; ++k) {
    const std::string name = "t" + std::to_string(10 + k);
    faces[name] = write_torus(in / (name + ".obj"), 8 + k % 17, 6 + k % 5);
  }
  // The batch's workers become this process's children when the batch dies, so it can reap them
  // and be sure none is left.
  REQUIRE(prctl(PR_SET_CHILD_SUBREAPER, 1) == 0);
  const std::string in_s = in.string(), out_s = out.string();
  const pid_t batch = fork();
  REQUIRE(batch >= 0);
  if (batch == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    execl(DISKIFY_BATCH_TOOL, DISKIFY_BATCH_TOOL, in_s.c_str(), "-o", out_s.c_str(), "-j", "2",
          "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it after a few rows, at an instant when a worker runs (guard against a hang: 2 min).
  using Clock = std::chrono::steady_clock;
  bool armed = false;
  for (const auto until = Clock::now() + std::chrono::minutes(2); Clock::now() < until;) {
    if (lines(out / "batch.jsonl").size() >= 4 && !live_children(batch).empty()) {
      armed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(batch, SIGKILL);
  int status = 0;
  waitpid(batch, &status, 0);
  const auto at_death = final_files(out);
  // Reap every orphaned worker; a worker that outlived the batch would finish its mesh and write.
  int orphans = 0;
  bool all_reaped = false;
  for (const auto until = Clock::now() + std::chrono::minutes(2); Clock::now() < until;) {
    int s = 0;
    const pid_t r = waitpid(-1, &s, WNOHANG);
    if (r > 0) {
      ++orphans;
    } else if (r < 0 && errno == ECHILD) {
      all_reaped = true;
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  prctl(PR_SET_CHILD_SUBREAPER, 0);
  REQUIRE(armed);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);
  CHECK(all_reaped);
  CHECK(orphans >= 1);
  // Nothing was written after the batch died.
  CHECK(final_files(out) == at_death);
  const std::size_t rows_at_death = rows(out / "batch.jsonl").size();
  CHECK(rows_at_death < std::size_t(n));

  // The same command again finishes the batch.
  CHECK(run_batch("'" + in_s + "' -o '" + out_s + "' -j 2 -q") == 0);
  std::size_t broken = 0;
  const auto ledger = rows(out / "batch.jsonl", &broken);
  CHECK(broken == 0);
  std::map<std::string, int> seen;
  for (const auto& r : ledger) {
    const std::string name = r["name"].get<std::string>();
    CAPTURE(name);
    ++seen[name];
    CHECK(r["status"] == "ok");
    CHECK(r["input"] == (in / (name + ".obj")).string());
  }
  CHECK(seen.size() == std::size_t(n));
  for (const auto& [name, expected_faces] : faces) {
    CAPTURE(name);
    CHECK(seen[name] == 1);
    // The row agrees with complete outputs: a report that parses and lists them, and an OBJ
    // with every input face.
    const auto report = nlohmann::json::parse(slurp(out / (name + ".json")), nullptr, false);
    REQUIRE(report.is_object());
    CHECK(report["mesh"]["faces"] == expected_faces);
    for (const auto& [key, path] : report["outputs"].items())
      CHECK(fs::exists(out / fs::path(path.get<std::string>()).filename()));
    CHECK(diskify::read_soup((out / (name + ".obj")).string()).n_faces() == expected_faces);
  }
  for (const auto& e : fs::directory_iterator(out))
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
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
  // Limits that are not numbers in range are refused before any worker starts (NaN passed
  // CLI11's checks; an infinite --memory would have overflowed the rlimit).
  for (const char* opt : {"--timeout nan", "--timeout 0", "--memory nan", "--memory inf"}) {
    CAPTURE(opt);
    const fs::path bad = fresh_dir("bad_limit");
    CHECK(run_batch("'" + in.string() + "' -o '" + bad.string() + "' " + opt) != 0);
    CHECK_FALSE(fs::exists(bad / "batch.jsonl"));
  }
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
