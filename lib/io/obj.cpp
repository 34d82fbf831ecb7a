// The OBJ parser, for read_soup and read_uv_obj.
//
// Why our own (measured on OpenMesh 9.0, Debian 12): OpenMesh's OBJ reader drops every `v` line
// it cannot parse ("v nan 0 0", "v 1e50 0 0") without an error, which silently shifts all later
// vertex indices; removes repeated indices from a face and then drops faces left with fewer than
// 3 corners (cube_degenerated.obj arrives as 12 faces instead of 14); maps index 0 to -1; reads
// coordinates as float. This parser reads coordinates as double, keeps every face verbatim
// (validated indices) and gives one-line errors naming the file, the line and the cause.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "io/detail.hpp"

namespace diskify::io_detail {
namespace {

/// The vt part of an OBJ face corner at p (just after the vertex index): "/vt", "/vt/vn",
/// "//vn" or nothing. Returns the 0-based vt index, or -1 when the corner has none; `n_uv` is the
/// number of `vt` lines so far (for relative indices). Leaves p after the vt index.
template <class Where>
int parse_corner_uv(const std::string& path, const char*& p, const char* end, int line,
                    std::size_t n_uv, const Where& where) {
  if (p >= end || *p != '/') return -1;
  ++p;
  if (p >= end || *p == '/' || is_space(*p) || *p == '#') return -1;  // "v//vn" or "v/"
  long long value = 0;
  if (!parse_int(p, end, value))
    fail(ErrorCode::parse, path,
         "line " + std::to_string(line) + ": malformed texture index in face corner " +
             quote_token(p, end));
  long long index;
  if (value > 0) {
    index = value - 1;  // checked against the final vt count at the end
  } else if (value < 0) {
    index = static_cast<long long>(n_uv) + value;  // relative: -1 is the last vt so far
    if (index < 0)
      fail(ErrorCode::invalid_input, path,
           where() + " has relative texture index " + std::to_string(value) + " but only " +
               std::to_string(n_uv) + " 'vt' lines precede it");
  } else {
    fail(ErrorCode::invalid_input, path, where() + " has texture index 0 (OBJ counts from 1)");
  }
  if (index > std::numeric_limits<int>::max())
    fail(ErrorCode::invalid_input, path, where() + " has a texture index out of range");
  return static_cast<int>(index);
}

}  // namespace

Soup read_obj(const std::string& path, const std::string& data, ObjTexcoords* tex) {
  Soup soup;
  std::vector<int> face_line;  // line of each face, for error messages
  std::vector<int> corners;
  std::string joined;  // a line continued with '\'
  LineReader lines(data);
  const char *b, *e;
  while (lines.next(b, e)) {
    const int line = lines.line();
    // Line continuation: a '\' at the end of a line joins the next one (not for comments,
    // which often end in a Windows path).
    const char* t = e;
    while (t > b && is_space(t[-1])) --t;
    if (t > b && t[-1] == '\\' && *skip_blanks(b, t) != '#') {
      joined.assign(b, t - 1);
      while (lines.next(b, e)) {
        t = e;
        while (t > b && is_space(t[-1])) --t;
        const bool more = t > b && t[-1] == '\\';
        joined.push_back(' ');
        joined.append(b, more ? t - 1 : e);
        if (!more) break;
      }
      b = joined.data();
      e = joined.data() + joined.size();
    }
    const char* p = skip_blanks(b, e);
    if (p == e || *p == '#') continue;
    const char* kw = p;
    while (p < e && !is_space(*p)) ++p;
    const std::size_t kwlen = static_cast<std::size_t>(p - kw);
    if (kwlen == 1 && kw[0] == 'v') {
      double xyz[3];
      for (double& c : xyz) {
        p = skip_blanks(p, e);
        if (!parse_double(p, e, c))
          fail(ErrorCode::parse, path,
               "line " + std::to_string(line) + ": malformed vertex (expected 'v x y z', got " +
                   quote_token(p, e) + ")");
      }
      if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
        fail(ErrorCode::invalid_input, path, non_finite_message(soup.points.size(), line));
      soup.points.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (tex && kwlen == 2 && kw[0] == 'v' && kw[1] == 't') {
      // vt u [v [w]]: non-finite values are kept (the evaluator reports them as a failure).
      double uv[2] = {0.0, 0.0};
      int count = 0;
      for (;;) {
        p = skip_blanks(p, e);
        if (p == e || *p == '#') break;
        double c = 0.0;
        if (count == 3 || !parse_double(p, e, c))
          fail(ErrorCode::parse, path,
               "line " + std::to_string(line) +
                   ": malformed texture coordinate (expected 'vt u [v [w]]', got " +
                   quote_token(p, e) + ")");
        if (count < 2) uv[count] = c;
        ++count;
      }
      if (count == 0)
        fail(ErrorCode::parse, path,
             "line " + std::to_string(line) + ": texture coordinate without values");
      tex->uvs.emplace_back(uv[0], uv[1]);
    } else if ((kwlen == 1 && kw[0] == 'f') || (kwlen == 2 && kw[0] == 'f' && kw[1] == 'o')) {
      corners.clear();
      const long long n_so_far = static_cast<long long>(soup.points.size());
      for (;;) {
        p = skip_blanks(p, e);
        if (p == e || *p == '#') break;
        long long value = 0;
        if (!parse_int(p, e, value))
          fail(ErrorCode::parse, path,
               "line " + std::to_string(line) + ": malformed face corner " + quote_token(p, e));
        auto where = [&]() {
          return "face " + std::to_string(soup.n_faces()) + " (line " + std::to_string(line) + ")";
        };
        if (tex) {
          tex->corner_uv.push_back(parse_corner_uv(path, p, e, line, tex->uvs.size(), where));
          tex->uv_line.push_back(line);
        }
        while (p < e && !is_space(*p)) ++p;  // skip "/vt/vn" (or what parse_corner_uv left)
        long long index;
        if (value > 0) {
          index = value - 1;  // checked against the final vertex count below
        } else if (value < 0) {
          index = n_so_far + value;  // relative: -1 is the last vertex defined so far
          if (index < 0)
            fail(ErrorCode::invalid_input, path,
                 where() + " has relative index " + std::to_string(value) + " but only " +
                     std::to_string(n_so_far) + " vertices precede it");
        } else {
          fail(ErrorCode::invalid_input, path, where() + " has vertex index 0 (OBJ counts from 1)");
        }
        if (index > std::numeric_limits<int>::max())
          fail(ErrorCode::invalid_input, path, where() + " has a vertex index out of range");
        corners.push_back(static_cast<int>(index));
      }
      soup.add_face(corners);
      face_line.push_back(line);
    }
    // Everything else (vn, vp, g, o, s, usemtl, mtllib, l, p, ...; vt unless `tex`) is
    // irrelevant here.
  }
  const long long n = static_cast<long long>(soup.n_vertices());
  for (std::size_t f = 0; f < soup.n_faces(); ++f)
    for (int k = 0; k < soup.degree(f); ++k)
      if (soup.face(f)[k] >= n)
        fail(ErrorCode::invalid_input, path,
             "face " + std::to_string(f) + " (line " + std::to_string(face_line[f]) +
                 ") references vertex " +
                 std::to_string(static_cast<long long>(soup.face(f)[k]) + 1) +
                 " but the file has only " + std::to_string(n) + " vertices");
  if (tex) {
    const long long n_uv = static_cast<long long>(tex->uvs.size());
    for (std::size_t c = 0; c < tex->corner_uv.size(); ++c)
      if (tex->corner_uv[c] >= n_uv)
        fail(ErrorCode::invalid_input, path,
             "line " + std::to_string(tex->uv_line[c]) + ": a face references texture coordinate " +
                 std::to_string(static_cast<long long>(tex->corner_uv[c]) + 1) +
                 " but the file has only " + std::to_string(n_uv) + " 'vt' lines");
  }
  return soup;
}

}  // namespace diskify::io_detail
