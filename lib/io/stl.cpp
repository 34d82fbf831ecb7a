// The STL parser (binary or ascii): vertices welded by exact coordinate, facets kept verbatim.
//
// Why our own (measured on OpenMesh 9.0, Debian 12): OpenMesh's STL reader drops facets that
// become degenerate after its exact-coordinate vertex welding, and in ascii files also facets
// with an unparsable coordinate; a truncated binary file reads as an empty mesh without an error.
// This parser reads ascii coordinates as double and gives one-line errors naming the file, the
// line and the cause. Vertices are welded by exact coordinate (as OpenMesh does, so the
// manifest's vertex counts hold), but faces that become degenerate are kept, for repair to count.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "io/detail.hpp"

namespace diskify::io_detail {
namespace {

class Welder {
 public:
  explicit Welder(Soup& soup) : soup_(soup) {}
  int add(double x, double y, double z) {
    // -0 and +0 are the same point.
    if (x == 0) x = 0;
    if (y == 0) y = 0;
    if (z == 0) z = 0;
    const Key key{x, y, z};
    auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    const int id = static_cast<int>(soup_.points.size());
    soup_.points.emplace_back(x, y, z);
    ids_.emplace(key, id);
    return id;
  }
  void reserve(std::size_t n) { ids_.reserve(n); }

 private:
  struct Key {
    double c[3];
    bool operator==(const Key& o) const {
      return c[0] == o.c[0] && c[1] == o.c[1] && c[2] == o.c[2];
    }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (double d : k.c) {
        std::uint64_t bits;
        std::memcpy(&bits, &d, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
        h ^= h >> 29;
      }
      return static_cast<std::size_t>(h);
    }
  };
  Soup& soup_;
  std::unordered_map<Key, int, Hash> ids_;
};

#if defined(__BYTE_ORDER__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the binary STL reader assumes little-endian");
#endif

Soup read_stl_binary(const std::string& path, const std::string& data, std::uint32_t n) {
  Soup soup;
  Welder weld(soup);
  weld.reserve(n / 2 + 1);
  soup.face_indices.reserve(3 * std::size_t(n));
  soup.face_offsets.reserve(std::size_t(n) + 1);
  const char* p = data.data() + 84;
  std::vector<int> corners(3);
  for (std::uint32_t f = 0; f < n; ++f, p += 50) {
    float c[12];                  // normal, 3 vertices
    std::memcpy(c, p, sizeof c);  // STL is little-endian, like every platform we build on
    for (int k = 0; k < 3; ++k) {
      const double x = c[3 + 3 * k], y = c[4 + 3 * k], z = c[5 + 3 * k];
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        fail(ErrorCode::invalid_input, path,
             "facet " + std::to_string(f) + " has a vertex with a non-finite coordinate");
      corners[k] = weld.add(x, y, z);
    }
    soup.add_face(corners);
  }
  return soup;
}

Soup read_stl_ascii(const std::string& path, const std::string& data) {
  Soup soup;
  Welder weld(soup);
  const char* p = data.data();
  const char* end = data.data() + data.size();
  int line = 1;
  // Token reader over the whole buffer (STL ascii is free-form), tracking line numbers.
  auto token = [&](const char*& b) -> std::size_t {
    while (p < end && (is_space(*p) || *p == '\n')) {
      if (*p == '\n') ++line;
      ++p;
    }
    b = p;
    while (p < end && !is_space(*p) && *p != '\n') ++p;
    return static_cast<std::size_t>(p - b);
  };
  auto rest_of_line = [&]() {
    while (p < end && *p != '\n') ++p;
  };
  auto is_kw = [](const char* b, std::size_t n, const char* kw) {
    return n == std::strlen(kw) && lower(std::string(b, n)) == kw;
  };
  auto truncated = [&](const std::string& what) {
    fail(ErrorCode::parse, path,
         "line " + std::to_string(line) + ": truncated or malformed ASCII STL (" + what + ")");
  };
  const char* b;
  std::size_t n = token(b);
  if (!is_kw(b, n, "solid")) truncated("expected 'solid'");
  rest_of_line();  // the solid's name
  bool closed = false;
  std::vector<int> corners;
  for (;;) {
    n = token(b);
    if (n == 0) break;
    if (is_kw(b, n, "endsolid")) {
      closed = true;
      rest_of_line();
      continue;
    }
    if (is_kw(b, n, "solid")) {  // several solids in one file
      closed = false;
      rest_of_line();
      continue;
    }
    if (!is_kw(b, n, "facet")) truncated("expected 'facet', got " + quote_token(b, end));
    if (closed) truncated("'facet' after 'endsolid'");
    rest_of_line();  // "normal nx ny nz"
    n = token(b);
    if (!is_kw(b, n, "outer")) truncated("expected 'outer loop'");
    rest_of_line();
    corners.clear();
    for (;;) {
      n = token(b);
      if (is_kw(b, n, "endloop")) break;
      if (!is_kw(b, n, "vertex")) truncated("expected 'vertex' or 'endloop'");
      double xyz[3];
      for (double& c : xyz) {
        token(b);
        const char* q = b;
        if (!parse_double(q, p, c) || q != p)
          truncated("malformed vertex coordinate " + quote_token(b, end));
      }
      if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
        fail(ErrorCode::invalid_input, path,
             "facet " + std::to_string(soup.n_faces()) + " (line " + std::to_string(line) +
                 ") has a vertex with a non-finite coordinate");
      corners.push_back(weld.add(xyz[0], xyz[1], xyz[2]));
    }
    n = token(b);
    if (!is_kw(b, n, "endfacet")) truncated("expected 'endfacet'");
    soup.add_face(corners);
  }
  if (!closed) truncated("no 'endsolid' at the end");
  return soup;
}

}  // namespace

Soup read_stl(const std::string& path, const std::string& data) {
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + 50 * std::uint64_t(n) == data.size()) return read_stl_binary(path, data, n);
  }
  std::size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  if (lower(data.substr(i, 5)) == "solid") {
    // A binary STL may also begin with "solid": an ascii file has no NUL bytes, a binary one
    // practically always has some in its first facets (attribute bytes, zero coordinates).
    const std::size_t probe = std::min<std::size_t>(data.size(), 4096);
    if (std::memchr(data.data(), '\0', probe) == nullptr) return read_stl_ascii(path, data);
  }
  if (data.size() < 84)
    fail(ErrorCode::parse, path, "not an STL file (too short for binary STL, no 'solid' keyword)");
  std::uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  fail(ErrorCode::parse, path,
       "truncated or malformed binary STL: header declares " + std::to_string(n) + " facets (" +
           std::to_string(84 + 50 * std::uint64_t(n)) + " bytes) but the file has " +
           std::to_string(data.size()) + " bytes");
}

}  // namespace diskify::io_detail
