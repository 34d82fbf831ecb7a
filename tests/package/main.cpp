#include <diskify/io.hpp>
#include <diskify/repair.hpp>
#include <diskify/segment.hpp>
#include <cstdio>
int main(int argc, char** argv) {
  if (argc < 2) return 2;
  auto soup = diskify::read_soup(argv[1]);
  auto r = diskify::repair(soup);
  auto s = diskify::segment(r.mesh);
  std::printf("%zu regions\n", s.regions);
  return s.regions > 0 ? 0 : 1;
}
