// libFuzzer target: read -> repair -> segment or cut -> parameterize -> squeeze -> pack -> write
// on small inputs (fuzz_checks.hpp: the first byte picks format, pipeline, method and boundary;
// inputs over a few hundred faces are skipped so that an execution stays fast).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // One scratch file per process (libFuzzer's -jobs run several), removed at exit.
  static const std::string scratch = [] {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("diskify-fuzz-pipeline-" + std::to_string(::getpid()) + ".obj"))
                                 .string();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove(std::filesystem::temp_directory_path() /
                                  ("diskify-fuzz-pipeline-" + std::to_string(::getpid()) + ".obj"),
                              ec);
    });
    return path;
  }();
  const std::string broken = diskify_fuzz::check_pipeline(data, size, scratch);
  if (!broken.empty()) {
    std::fprintf(stderr, "fuzz_pipeline: %s\n", broken.c_str());
    std::abort();
  }
  return 0;
}
