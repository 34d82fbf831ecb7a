// libFuzzer target: the OBJ readers (read_soup's and read_uv_obj's) on arbitrary bytes
// (fuzz_checks.hpp says what is checked).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::string broken = diskify_fuzz::check_reader(bytes, "obj");
  if (broken.empty()) broken = diskify_fuzz::check_uv_reader(bytes);
  if (!broken.empty()) {
    std::fprintf(stderr, "fuzz_obj: %s\n", broken.c_str());
    std::abort();
  }
  return 0;
}
