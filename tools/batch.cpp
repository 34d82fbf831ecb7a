// diskify-batch: runs diskify-segment or diskify-cut over a whole dataset, one isolated worker
// process per mesh, with a per-mesh time and memory limit, sharding and resumption.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"
#include "diskify/error.hpp"
#include "gallery.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Output base name for each input: its stem, with "-2", "-3"... for repeated stems, so the
/// mapping depends only on the (sorted) input list.
std::vector<std::string> output_names(const std::vector<std::string>& files) {
  std::map<std::string, int> seen;
  std::vector<std::string> names;
  for (const auto& f : files) {
    const std::string stem = fs::path(f).stem().string();
    const int n = ++seen[stem];
    names.push_back(n == 1 ? stem : stem + "-" + std::to_string(n));
  }
  return names;
}

struct Job {
  std::size_t index;
  pid_t pid = -1;
  Clock::time_point start;
};

struct Outcome {
  std::string status;  // ok, failed, timeout, crashed, skipped
  int exit_code = 0;
  double seconds = 0.0;
  std::string detail;
};

std::string last_error_line(const std::string& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find("error") != std::string::npos) last = line;
  return last;
}

/// OUTDIR/batch.jsonl, one JSON object per line. Each row goes out in one write(2) on a file
/// opened with O_APPEND, so a batch killed at any instant leaves whole rows, and at most an
/// unterminated last line, which the next batch ends with a newline and every reader skips.
class Ledger {
 public:
  explicit Ledger(const std::string& path) : path_(path) {
    {
      std::ifstream in(path, std::ios::binary);
      std::string line;
      while (std::getline(in, line)) {
        const auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
        if (j.is_object() && j.contains("name") && j["name"].is_string() && j.contains("status") &&
            j["status"].is_string())
          last_status_[j["name"].get<std::string>()] = j["status"].get<std::string>();
      }
    }
    fd_ = open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw diskify::Error(diskify::ErrorCode::io,
                           path + ": cannot write (" + std::strerror(errno) + ")");
    // A batch killed in the middle of a row leaves a partial line: end it, so the next row is
    // whole and readers skip only the broken one.
    const int rd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    char last = '\n';
    if (rd >= 0) {
      const off_t size = lseek(rd, 0, SEEK_END);
      if (size > 0 && pread(rd, &last, 1, size - 1) != 1) last = '\n';
      close(rd);
    }
    if (last != '\n') write_all("\n");
  }
  Ledger(const Ledger&) = delete;
  Ledger& operator=(const Ledger&) = delete;
  ~Ledger() { close(fd_); }

  /// The status of the last row for `name`, "" if it has none.
  std::string last_status(const std::string& name) const {
    const auto it = last_status_.find(name);
    return it == last_status_.end() ? std::string() : it->second;
  }

  void append(const nlohmann::json& row) {
    write_all(row.dump() + "\n");
    last_status_[row["name"].get<std::string>()] = row["status"].get<std::string>();
  }

 private:
  void write_all(const std::string& text) {
    std::size_t at = 0;
    while (at < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + at, text.size() - at);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        throw diskify::Error(diskify::ErrorCode::io,
                             path_ + ": cannot write (" + std::strerror(errno) + ")");
      at += std::size_t(n);
    }
  }

  std::string path_;
  int fd_ = -1;
  std::map<std::string, std::string> last_status_;
};

/// The report of a finished mesh, or null. The tools write the report last (atomically, after
/// every other output), so a report that parses and whose listed outputs all exist means the
/// mesh is complete. Outputs are looked up by file name in `outdir`: the paths in the report are
/// as the batch that ran it spelled them.
nlohmann::json finished_report(const std::string& report, const std::string& outdir) {
  std::ifstream in(report, std::ios::binary);
  if (!in) return nullptr;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return nullptr;
  if (j.contains("outputs") && j["outputs"].is_object())
    for (const auto& [key, value] : j["outputs"].items())
      if (!value.is_string() ||
          !fs::exists(fs::path(outdir) / fs::path(value.get<std::string>()).filename()))
        return nullptr;
  return j;
}

/// The row of a mesh whose report exists but that batch.jsonl does not record as ok: a batch was
/// killed after its worker finished and before it wrote the row.
nlohmann::json recovered_row(const std::string& input, const std::string& name,
                             const nlohmann::json& report) {
  double seconds = 0.0;
  if (report.contains("seconds") && report["seconds"].is_object())
    for (const auto& [stage, t] : report["seconds"].items())
      if (t.is_number()) seconds += t.get<double>();
  return {{"input", input},     {"name", name}, {"status", "ok"},   {"exit_code", 0},
          {"seconds", seconds}, {"detail", ""}, {"recovered", true}};
}

/// Removes the temporaries ("<output>.tmp-<pid>") that killed workers left for this shard's
/// meshes (no worker of this shard runs yet). A temporary belongs to the mesh whose name is the
/// longest one that, followed by '.', starts the file name, so meshes of other shards sharing the
/// folder are left alone.
void remove_stale_temporaries(const std::string& outdir, const std::vector<std::string>& names,
                              const std::set<std::size_t>& mine) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < names.size(); ++i) index.emplace(names[i], i);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(outdir, ec)) {
    const std::string n = e.path().filename().string();
    const auto at = n.rfind(".tmp-");
    if (at == std::string::npos || at + 5 == n.size() ||
        n.find_first_not_of("0123456789", at + 5) != std::string::npos)
      continue;
    const std::string base = n.substr(0, at);
    for (auto dot = base.rfind('.'); dot != std::string::npos && dot > 0;
         dot = base.rfind('.', dot - 1)) {
      const auto it = index.find(base.substr(0, dot));
      if (it == index.end()) continue;
      if (mine.count(it->second)) fs::remove(e.path(), ec);
      break;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  tools::use_huge_pages(argv);
  CLI::App app{
      "diskify-batch: run diskify-segment or diskify-cut over many meshes, one isolated process "
      "per mesh. A mesh that fails, crashes, runs out of memory or time is recorded and the batch "
      "goes on. Results go to OUTDIR/<name>.obj (+ the tool's other files) and one JSON line per "
      "mesh to OUTDIR/batch.jsonl; a rerun skips meshes whose report and outputs exist (recording "
      "any that a killed batch left without a row) and reruns the rest. Workers die with the "
      "batch. With --gallery, every mesh also gets pictures and OUTDIR/index.html shows them all."};
  std::vector<std::string> inputs, tool_args;
  std::string outdir, tool = "segment", shard = "0/1";
  int jobs = 1;
  double timeout = 600.0, memory_mb = 0.0;
  bool force = false, quiet = false, gallery = false;
  int gallery_size = 384;
  app.add_option("INPUTS", inputs,
                 "mesh files, folders (every .obj .off .ply .stl inside) and manifests (.txt, "
                 ".tsv or .csv with a mesh path per line)")
      ->required();
  app.add_option("-o,--output-dir", outdir, "folder for the results (created)")->required();
  app.add_option("--tool", tool, "segment (diskify-segment) or cut (diskify-cut)")
      ->check(CLI::IsMember({"segment", "cut"}))
      ->capture_default_str();
  app.add_option("-j,--jobs", jobs, "worker processes at once")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--shard", shard,
                 "I/N: process only the meshes whose index in the sorted input list is I mod N "
                 "(0 <= I < N), to split a dataset across machines")
      ->capture_default_str();
  app.add_option("--timeout", timeout, "seconds per mesh before the worker is killed")
      ->check(CLI::PositiveNumber)
      ->check(tools::not_nan_check())
      ->capture_default_str();
  // Finite: the limit becomes an rlim_t (1e12 MiB is far above any address space).
  app.add_option("--memory", memory_mb, "address-space limit per worker in MiB (0 = none)")
      ->check(CLI::Range(0.0, 1e12))
      ->check(tools::not_nan_check())
      ->capture_default_str();
  app.add_flag("--force", force, "rerun meshes that already have a report");
  app.add_flag("-q,--quiet", quiet, "no progress lines");
  app.add_flag("--gallery", gallery,
               "each mesh also writes <name>.layout.png, <name>.regions.png and "
               "<name>.checker.png and its metrics (--metrics); at the end OUTDIR/index.html "
               "shows every mesh of the run (also the ones a resume skipped), failures with "
               "their error");
  app.add_option("--gallery-size", gallery_size, "side in pixels of the gallery's pictures")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  app.add_option("--tool-args", tool_args,
                 "extra arguments for the tool, e.g. --tool-args=--metric --tool-args=isophotic")
      ->allow_extra_args(false);
  return tools::tool_main(app, argc, argv, "diskify-batch", [&]() -> int {
    std::size_t shard_index = 0, shard_count = 1;
    {
      const auto slash = shard.find('/');
      bool ok = slash != std::string::npos;
      try {
        if (ok) {
          shard_index = std::stoul(shard.substr(0, slash));
          shard_count = std::stoul(shard.substr(slash + 1));
        }
      } catch (const std::exception&) {
        ok = false;
      }
      if (!ok || shard_count == 0 || shard_index >= shard_count)
        throw diskify::Error(diskify::ErrorCode::invalid_option,
                             "--shard: expected I/N with 0 <= I < N, got '" + shard + "'");
    }
    // --gallery names the pictures itself; the tools refuse an option given twice.
    bool tool_metrics = false;
    for (const auto& arg : tool_args) {
      const std::string option = arg.substr(0, arg.find('='));
      tool_metrics = tool_metrics || option == "--metrics";
      if (gallery && (option == "--layout" || option == "--render" || option == "--checker" ||
                      option == "--picture-size"))
        throw diskify::Error(
            diskify::ErrorCode::invalid_option,
            "--tool-args: " + option + " is set by --gallery (use --gallery-size for the size)");
    }
    const std::vector<std::string> all = tools::collect_mesh_files(inputs);
    if (all.empty()) throw diskify::Error(diskify::ErrorCode::io, "no mesh files found");
    const std::vector<std::string> all_names = output_names(all);
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < all.size(); ++i)
      if (i % shard_count == shard_index) mine.push_back(i);

    fs::create_directories(outdir);
    const fs::path self = fs::read_symlink("/proc/self/exe");
    const std::string exe =
        (self.parent_path() / (tool == "segment" ? "diskify-segment" : "diskify-cut")).string();
    if (access(exe.c_str(), X_OK) != 0)
      throw diskify::Error(diskify::ErrorCode::io, exe + ": tool not found next to diskify-batch");

    auto report_of = [&](std::size_t i) {
      return (fs::path(outdir) / all_names[i]).string() + ".json";
    };
    Ledger ledger((fs::path(outdir) / "batch.jsonl").string());
    std::vector<std::size_t> todo;
    std::size_t skipped = 0, recovered = 0;
    for (std::size_t i : mine) {
      const nlohmann::json report =
          force ? nlohmann::json() : finished_report(report_of(i), outdir);
      if (report.is_null()) {
        todo.push_back(i);
        continue;
      }
      ++skipped;
      // Done, but a batch killed between the worker's exit and its row never recorded it.
      if (ledger.last_status(all_names[i]) != "ok") {
        ledger.append(recovered_row(all[i], all_names[i], report));
        ++recovered;
      }
    }
    remove_stale_temporaries(outdir, all_names, std::set<std::size_t>(mine.begin(), mine.end()));

    const auto batch_start = Clock::now();
    std::size_t done = 0, failures = 0;
    std::vector<Job> running;
    std::size_t next = 0;
    const pid_t batch_pid = getpid();
    const bool user_threads =
        std::any_of(tool_args.begin(), tool_args.end(),
                    [](const std::string& a) { return a.rfind("--threads", 0) == 0; });
    const int worker_threads =
        std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / std::max(1, jobs));
    auto launch = [&](std::size_t i) {
      const std::string out = (fs::path(outdir) / all_names[i]).string();
      const std::string log = out + ".log";
      std::vector<std::string> args = {exe,          all[i],     "-q",         "-o",
                                       out + ".obj", "--report", out + ".json"};
      if (gallery) {
        args.insert(args.end(),
                    {"--layout", out + ".layout.png", "--render", out + ".regions.png", "--checker",
                     out + ".checker.png", "--picture-size", std::to_string(gallery_size)});
        if (!tool_metrics) args.push_back("--metrics");
      }
      // The machine's cores shared among the workers, unless the tool's arguments say otherwise.
      if (!user_threads) args.insert(args.end(), {"--threads", std::to_string(worker_threads)});
      args.insert(args.end(), tool_args.begin(), tool_args.end());
      const pid_t pid = fork();
      if (pid < 0) throw diskify::Error(diskify::ErrorCode::internal, "fork failed");
      if (pid == 0) {
        // The worker dies with the batch (SIGKILL included): it must not go on and write
        // outputs that no row will ever record. If the batch died before prctl, exit now.
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != batch_pid) _exit(127);
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
          dup2(fd, 1);
          dup2(fd, 2);
          close(fd);
        }
        if (memory_mb > 0) {
          rlimit lim{};
          lim.rlim_cur = lim.rlim_max = rlim_t(memory_mb * 1024.0 * 1024.0);
          setrlimit(RLIMIT_AS, &lim);
        }
        std::vector<char*> cargs;
        for (auto& s : args) cargs.push_back(s.data());
        cargs.push_back(nullptr);
        execv(exe.c_str(), cargs.data());
        _exit(127);
      }
      running.push_back({i, pid, Clock::now()});
    };
    auto finish = [&](const Job& job, int status, bool timed_out) {
      Outcome o;
      o.seconds = std::chrono::duration<double>(Clock::now() - job.start).count();
      const std::string out = (fs::path(outdir) / all_names[job.index]).string();
      if (timed_out) {
        o.status = "timeout";
        o.detail = "killed after " + std::to_string(timeout) + " s";
      } else if (WIFSIGNALED(status)) {
        o.status = "crashed";
        o.detail = std::string("signal ") + strsignal(WTERMSIG(status));
      } else {
        o.exit_code = WEXITSTATUS(status);
        o.status = o.exit_code == 0 ? "ok" : "failed";
        if (o.exit_code != 0) o.detail = last_error_line(out + ".log");
      }
      if (o.status != "ok") {
        ++failures;
        // A killed worker leaves its temporaries ("<file>.tmp-<pid>"); the tools never leave a
        // half-written output under a final name. A failed mesh must not count as done on resume.
        std::error_code ec;
        fs::remove(out + ".json", ec);
        const std::string prefix = all_names[job.index] + ".";
        const std::string suffix = ".tmp-" + std::to_string(job.pid);
        for (const auto& e : fs::directory_iterator(outdir, ec)) {
          const std::string n = e.path().filename().string();
          if (n.rfind(prefix, 0) == 0 && n.size() > suffix.size() &&
              n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
            fs::remove(e.path(), ec);
        }
      }
      ledger.append({{"input", all[job.index]},
                     {"name", all_names[job.index]},
                     {"status", o.status},
                     {"exit_code", o.exit_code},
                     {"seconds", o.seconds},
                     {"detail", o.detail},
                     {"recovered", false}});
      ++done;
      if (!quiet) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - batch_start).count();
        const double rate = elapsed > 0 ? double(done) / elapsed : 0.0;
        const double eta = rate > 0 ? double(todo.size() - done) / rate : 0.0;
        std::fprintf(stderr, "[diskify-batch] %zu/%zu %s: %s%s%s (%.2f meshes/s, ETA %.0f s)\n",
                     done, todo.size(), all_names[job.index].c_str(), o.status.c_str(),
                     o.detail.empty() ? "" : " - ", o.detail.c_str(), rate, eta);
      }
    };
    if (!quiet && skipped)
      std::fprintf(stderr,
                   "[diskify-batch] %zu meshes already done, skipped (%zu recorded from their "
                   "reports)\n",
                   skipped, recovered);
    while (next < todo.size() || !running.empty()) {
      while (next < todo.size() && running.size() < std::size_t(jobs)) launch(todo[next++]);
      bool progressed = false;
      for (std::size_t k = 0; k < running.size();) {
        int status = 0;
        const pid_t r = waitpid(running[k].pid, &status, WNOHANG);
        const double age = std::chrono::duration<double>(Clock::now() - running[k].start).count();
        if (r == running[k].pid) {
          finish(running[k], status, false);
        } else if (age > timeout) {
          kill(running[k].pid, SIGKILL);
          waitpid(running[k].pid, &status, 0);
          finish(running[k], status, true);
        } else {
          ++k;
          continue;
        }
        running.erase(running.begin() + std::ptrdiff_t(k));
        progressed = true;
      }
      if (!progressed) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::fprintf(stderr, "[diskify-batch] shard %zu/%zu: %zu run, %zu failed, %zu skipped\n",
                 shard_index, shard_count, todo.size(), failures, skipped);
    if (gallery) {
      std::vector<std::string> names;
      for (std::size_t i : mine) names.push_back(all_names[i]);
      const std::string page = tools::write_gallery(outdir, names);
      if (!quiet) std::fprintf(stderr, "[diskify-batch] gallery: %s\n", page.c_str());
    }
    return failures == 0 ? 0 : 3;
  });
}
