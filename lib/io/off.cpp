// The OFF parser (ascii; [ST][C][N]OFF). Header, then one vertex per line, then one face per
// line.
//
// Why our own (measured on OpenMesh 9.0, Debian 12): OpenMesh's OFF reader has no '#' comments
// (the counts line is then read as garbage: 32572 empty faces from a 5-face file); a truncated
// file silently repeats its last face up to the declared count; huge declared counts run (almost)
// forever; "nan" leaves later values uninitialised; counts on the header line ("OFF 4 1 0") read
// as an empty mesh; "OFF BINARY" is read little-endian (Geomview specifies big-endian) and
// misparses faces. We read ascii OFF ourselves and reject binary OFF; coordinates are read as
// double, every face is kept verbatim (validated indices), and errors name the file, the line
// and the cause.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io/detail.hpp"

namespace diskify::io_detail {

Soup read_off(const std::string& path, const std::string& data) {
  LineReader lines(data);
  const char *b = nullptr, *e = nullptr;
  // Next line that is not blank or a comment; '#' starts a comment anywhere on a line.
  auto next_content = [&](const char*& p, const char*& q) {
    while (lines.next(b, e)) {
      const void* hash = std::memchr(b, '#', static_cast<std::size_t>(e - b));
      q = hash ? static_cast<const char*>(hash) : e;
      p = skip_blanks(b, q);
      if (p < q) return true;
    }
    return false;
  };
  const char *p, *q;
  if (!next_content(p, q)) fail(ErrorCode::parse, path, "not an OFF file (no header)");
  const char* kw = p;
  while (p < q && !is_space(*p)) ++p;
  const std::string keyword(kw, p);
  {
    // [ST][C][N][4][n]OFF
    std::size_t i = 0;
    if (keyword.compare(0, 2, "ST") == 0) i = 2;
    if (i < keyword.size() && keyword[i] == 'C') ++i;
    if (i < keyword.size() && keyword[i] == 'N') ++i;
    const std::string rest = keyword.substr(i);
    if (rest == "4OFF" || rest == "nOFF" || rest == "4nOFF")
      fail(ErrorCode::parse, path, "unsupported OFF variant '" + keyword + "' (only 3D OFF)");
    if (rest.size() > 3 && rest.compare(0, 3, "OFF") == 0 &&
        std::isdigit(static_cast<unsigned char>(rest[3])))
      p = kw + i + 3;  // "OFF490 976 0": counts glued to the keyword (a known ModelNet defect)
    else if (rest != "OFF")
      fail(ErrorCode::parse, path,
           "not an OFF file (first keyword is " + quote_token(kw, q) + ", expected 'OFF')");
  }
  p = skip_blanks(p, q);
  if (p < q && lower(std::string(p, std::min<const char*>(q, p + 6))) == "binary")
    fail(ErrorCode::parse, path, "binary OFF is not supported (convert it to PLY or ascii OFF)");
  if (p == q && !next_content(p, q))
    fail(ErrorCode::parse, path, "truncated OFF file (no vertex and face counts)");
  long long nv = -1, nf = -1;
  if (!parse_int(p, q, nv) || !parse_int(p = skip_blanks(p, q), q, nf) || nv < 0 || nf < 0)
    fail(ErrorCode::parse, path,
         "line " + std::to_string(lines.line()) + ": malformed OFF counts (expected 'nV nF nE')");
  if (nv > std::numeric_limits<int>::max() || nf > std::numeric_limits<int>::max())
    fail(ErrorCode::parse, path,
         "line " + std::to_string(lines.line()) + ": OFF counts " + std::to_string(nv) + " " +
             std::to_string(nf) + " exceed " + std::to_string(std::numeric_limits<int>::max()));

  Soup soup;
  // Never reserve blindly from header counts: a vertex line takes at least 6 bytes.
  const std::size_t cap = data.size() / 6 + 1;
  soup.points.reserve(std::min<std::size_t>(static_cast<std::size_t>(nv), cap));
  soup.face_offsets.reserve(std::min<std::size_t>(static_cast<std::size_t>(nf), cap) + 1);
  auto truncated = [&]() {
    fail(ErrorCode::parse, path,
         "truncated OFF file: header declares " + std::to_string(nv) + " vertices and " +
             std::to_string(nf) + " faces, found " + std::to_string(soup.n_vertices()) +
             " vertices and " + std::to_string(soup.n_faces()) + " faces");
  };
  for (long long v = 0; v < nv; ++v) {
    if (!next_content(p, q)) truncated();
    double xyz[3];
    for (double& c : xyz) {
      p = skip_blanks(p, q);
      if (!parse_double(p, q, c))
        fail(ErrorCode::parse, path,
             "line " + std::to_string(lines.line()) + ": malformed vertex " + std::to_string(v) +
                 " (got " + quote_token(p, q) + ")");
    }
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
      fail(ErrorCode::invalid_input, path,
           non_finite_message(static_cast<std::size_t>(v), lines.line()));
    soup.points.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  std::vector<int> corners;
  for (long long f = 0; f < nf; ++f) {
    if (!next_content(p, q)) truncated();
    auto where = [&]() {
      return "face " + std::to_string(f) + " (line " + std::to_string(lines.line()) + ")";
    };
    long long degree = 0;
    if (!parse_int(p, q, degree) || degree < 0)
      fail(ErrorCode::parse, path, where() + ": malformed face (got " + quote_token(p, q) + ")");
    corners.clear();
    for (long long k = 0; k < degree; ++k) {
      p = skip_blanks(p, q);
      long long index = 0;
      if (p == q)
        fail(ErrorCode::parse, path,
             where() + " declares " + std::to_string(degree) + " corners but lists " +
                 std::to_string(k));
      if (!parse_int(p, q, index) || (p < q && *p == '/'))
        fail(ErrorCode::parse, path, where() + ": malformed vertex index " + quote_token(p, q));
      if (index < 0 || index >= nv)
        fail(ErrorCode::invalid_input, path,
             where() + " references vertex " + std::to_string(index) + " but the file has " +
                 std::to_string(nv) + " vertices");
      corners.push_back(static_cast<int>(index));
    }
    soup.add_face(corners);  // anything after the indices (a face color) is ignored
  }
  return soup;
}

}  // namespace diskify::io_detail
