// libFuzzer target: the OFF reader on arbitrary bytes (fuzz_checks.hpp says what is checked).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string broken = diskify_fuzz::check_reader(bytes, "off");
  if (!broken.empty()) {
    std::fprintf(stderr, "fuzz_off: %s\n", broken.c_str());
    std::abort();
  }
  return 0;
}
