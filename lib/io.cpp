// Reading polygon soups from OBJ / OFF / PLY / STL and writing Diskify's results.
//
// Which parser reads which format, and why (measured on OpenMesh 9.0, Debian 12):
//
//  * PLY (ascii and binary, any endianness, extra elements): OpenMesh's PLY reader, through
//    IOManager().read() and our own BaseImporter (SoupImporter) that records every vertex and
//    every face verbatim. The reader passes faces exactly as stored (repeated and out-of-range
//    indices included) and reports binary truncation. Around it we parse the header counts
//    ourselves (a truncated ascii body can still "succeed" with fewer elements) and scan an ascii
//    body for tokens that are not finite numbers: on "nan" OpenMesh's ascii reader silently
//    turns the rest of the file into zeros and empty faces and still returns true.
//    OpenMesh delivers PLY coordinates as float (BaseImporter::set_point takes a Vec3f), so a
//    PLY with `double` coordinates is rounded to float.
//
//  * OBJ, ascii OFF and STL: our own parsers below, because OpenMesh's readers change the data
//    for these formats, which read_soup's contract forbids:
//      OBJ: drops every `v` line it cannot parse ("v nan 0 0", "v 1e50 0 0") without an error,
//           which silently shifts all later vertex indices; removes repeated indices from a face
//           and then drops faces left with fewer than 3 corners (cube_degenerated.obj arrives as
//           12 faces instead of 14); maps index 0 to -1; reads coordinates as float.
//      OFF: no '#' comments (the counts line is then read as garbage: 32572 empty faces from a
//           5-face file); a truncated file silently repeats its last face up to the declared
//           count; huge declared counts run (almost) forever; "nan" leaves later values
//           uninitialised; counts on the header line ("OFF 4 1 0") read as an empty mesh;
//           "OFF BINARY" is read little-endian (Geomview specifies big-endian) and misparses
//           faces. We read ascii OFF ourselves and reject binary OFF.
//      STL: drops facets that become degenerate after its exact-coordinate vertex welding, and
//           in ascii files also facets with an unparsable coordinate; a truncated binary file
//           reads as an empty mesh without an error.
//    Our parsers read coordinates as double, keep every face verbatim (validated indices) and
//    give one-line errors naming the file, the line and the cause. STL vertices are welded by
//    exact coordinate (as OpenMesh does, so the manifest's vertex counts hold), but faces that
//    become degenerate are kept, for repair to count.

// OpenMesh's VectorT default constructor leaves its values uninitialised, and GCC 12 at -O2
// may then warn inside OpenMesh::PropertyT<VectorT<double, N>>::push_back (instantiated by
// any use of the mesh), reporting a libstdc++ header line, depending on inlining. A false
// positive (the value is overwritten before use), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "diskify/io.hpp"

#include <unistd.h>
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "diskify/error.hpp"

namespace diskify {
namespace {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------------------------
// Small helpers
// ------------------------------------------------------------------------------------------

[[noreturn]] void fail(ErrorCode code, const std::string& path, const std::string& what) {
  throw Error(code, path + ": " + what);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Reads the whole file after checking it exists, is a regular readable file and is non-empty.
std::string read_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) fail(ErrorCode::io, path, "no such file");
  if (fs::is_directory(st)) fail(ErrorCode::io, path, "is a directory, not a mesh file");
  if (!fs::is_regular_file(st)) fail(ErrorCode::io, path, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    fail(ErrorCode::io, path,
         std::string("cannot open for reading (") + std::strerror(errno) + ")");
  std::string data;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) fail(ErrorCode::io, path, "cannot determine the file size");
  in.seekg(0, std::ios::beg);
  data.resize(static_cast<std::size_t>(size));
  if (size > 0) in.read(&data[0], size);
  if (!in || in.gcount() != size) fail(ErrorCode::io, path, "read error");
  if (data.empty()) fail(ErrorCode::parse, path, "file is empty");
  return data;
}

/// Parses a double at [p, end) (no leading blanks). Accepts a leading '+', "nan" and "inf"
/// (returned as such: the caller checks finiteness); an overflowing literal becomes +-inf and
/// an underflowing one is rounded like strtod does. Returns false if there is no number or it is
/// followed by something other than a blank, a '#' (comment) or the end.
bool parse_double(const char*& p, const char* end, double& out) {
  const char* q = p;
  if (q + 1 < end && *q == '+' && q[1] != '-' && q[1] != '+') ++q;
  auto r = std::from_chars(q, end, out);
  if (r.ec == std::errc::result_out_of_range) {
    std::string copy(q, r.ptr);
    out = std::strtod(copy.c_str(), nullptr);  // +-HUGE_VAL on overflow, tiny or 0 on underflow
  } else if (r.ec != std::errc()) {
    return false;
  }
  if (r.ptr < end && !is_space(*r.ptr) && *r.ptr != '\n' && *r.ptr != '#') return false;
  p = r.ptr;
  return true;
}

/// Parses a (signed) integer token; true if it is followed by a blank, '/', '#', '\n' or the
/// end.
bool parse_int(const char*& p, const char* end, long long& out) {
  const char* q = p;
  if (q + 1 < end && *q == '+' && q[1] != '-' && q[1] != '+') ++q;
  auto r = std::from_chars(q, end, out);
  if (r.ec != std::errc()) return false;
  if (r.ptr < end && !is_space(*r.ptr) && *r.ptr != '\n' && *r.ptr != '/' && *r.ptr != '#')
    return false;
  p = r.ptr;
  return true;
}

const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_space(*p)) ++p;
  return p;
}

std::string quote_token(const char* p, const char* end) {
  const char* q = p;
  while (q < end && !is_space(*q) && *q != '\n' && q - p < 40) ++q;
  return "'" + std::string(p, q) + "'";
}

/// Iterates over the lines of a buffer, counting line numbers (1-based).
class LineReader {
 public:
  LineReader(const std::string& data, std::size_t start = 0)
      : p_(data.data() + start), end_(data.data() + data.size()) {}
  /// Next line without its '\n' (a '\r' before it stays: callers treat it as a blank).
  bool next(const char*& b, const char*& e) {
    if (p_ >= end_) return false;
    b = p_;
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    e = nl ? static_cast<const char*>(nl) : end_;
    p_ = nl ? e + 1 : end_;
    ++line_;
    return true;
  }
  int line() const { return line_; }

 private:
  const char* p_;
  const char* end_;
  int line_ = 0;
};

std::string non_finite_message(std::size_t vertex, int line) {
  std::string s = "vertex " + std::to_string(vertex);
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s + " has a non-finite coordinate";
}

/// Checks made for every format after parsing: at least one face, finite coordinates, indices
/// in range.
void validate_soup(const std::string& path, const Soup& soup) {
  if (soup.n_faces() == 0)
    fail(ErrorCode::invalid_input, path,
         "no faces (" + std::to_string(soup.n_vertices()) + " vertices, 0 faces)");
  for (std::size_t v = 0; v < soup.n_vertices(); ++v) {
    const Vec3& p = soup.points[v];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      fail(ErrorCode::invalid_input, path, non_finite_message(v, 0));
  }
  const long long n = static_cast<long long>(soup.n_vertices());
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* idx = soup.face(f);
    for (int k = 0; k < soup.degree(f); ++k) {
      if (idx[k] < 0)
        fail(
            ErrorCode::invalid_input, path,
            "face " + std::to_string(f) + " has a negative vertex index " + std::to_string(idx[k]));
      if (idx[k] >= n)
        fail(ErrorCode::invalid_input, path,
             "face " + std::to_string(f) + " references vertex " + std::to_string(idx[k]) +
                 " but the file has only " + std::to_string(n) + " vertices");
    }
  }
}

// ------------------------------------------------------------------------------------------
// OBJ
// ------------------------------------------------------------------------------------------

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

/// What read_obj captures besides the soup when read_uv_obj asks for it.
struct ObjTexcoords {
  std::vector<Vec2> uvs;       ///< `vt` lines in file order (u, v; v = 0 when absent)
  std::vector<int> corner_uv;  ///< per entry of soup.face_indices: 0-based vt index, -1 if none
  std::vector<int> uv_line;    ///< per corner_uv entry, its line (for the final range check)
};

/// The OBJ parser of read_soup and read_uv_obj. With `tex` null, `vt` lines and the "/vt/vn"
/// part of face corners are skipped unread, exactly as read_soup always did; with `tex`, they are
/// parsed and validated (malformed values, index 0, out-of-range and relative indices).
Soup read_obj(const std::string& path, const std::string& data, ObjTexcoords* tex = nullptr) {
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
                 ") references vertex " + std::to_string(soup.face(f)[k] + 1) +
                 " but the file has only " + std::to_string(n) + " vertices");
  if (tex) {
    const long long n_uv = static_cast<long long>(tex->uvs.size());
    for (std::size_t c = 0; c < tex->corner_uv.size(); ++c)
      if (tex->corner_uv[c] >= n_uv)
        fail(ErrorCode::invalid_input, path,
             "line " + std::to_string(tex->uv_line[c]) + ": a face references texture coordinate " +
                 std::to_string(tex->corner_uv[c] + 1) + " but the file has only " +
                 std::to_string(n_uv) + " 'vt' lines");
  }
  return soup;
}

// ------------------------------------------------------------------------------------------
// OFF (ascii; [ST][C][N]OFF). Header, then one vertex per line, then one face per line.
// ------------------------------------------------------------------------------------------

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
  if (!parse_int(p, q, nv) || !parse_int(p = skip_blanks(p, q), q, nf) || nv < 0 || nf < 0 ||
      nv > std::numeric_limits<int>::max() || nf > std::numeric_limits<int>::max())
    fail(ErrorCode::parse, path,
         "line " + std::to_string(lines.line()) + ": malformed OFF counts (expected 'nV nF nE')");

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

// ------------------------------------------------------------------------------------------
// STL (binary or ascii), vertices welded by exact coordinate, facets kept verbatim.
// ------------------------------------------------------------------------------------------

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

// ------------------------------------------------------------------------------------------
// PLY through OpenMesh
// ------------------------------------------------------------------------------------------

/// Captures what OpenMesh prints (reader diagnostics go to omerr / omlog, which forward to
/// std::cerr / std::clog) while alive, by swapping the stream buffers of std::cerr and
/// std::clog. (Re-connecting OpenMesh's multiplexed streams instead would leak: its
/// mostream::disconnect never frees the target it allocated in connect.) Not thread-safe:
/// these streams are process-global.
class OpenMeshLogCapture {
 public:
  OpenMeshLogCapture()
      : old_err_(std::cerr.rdbuf(buffer_.rdbuf())), old_log_(std::clog.rdbuf(buffer_.rdbuf())) {}
  ~OpenMeshLogCapture() {
    flush();
    std::cerr.rdbuf(old_err_);
    std::clog.rdbuf(old_log_);
  }
  OpenMeshLogCapture(const OpenMeshLogCapture&) = delete;
  OpenMeshLogCapture& operator=(const OpenMeshLogCapture&) = delete;

  /// The distinct messages so far, on one line. The PLY reader's header warnings ("Unsupported
  /// keyword : obj_info", "unsupported element type: camera") are left out when there is
  /// anything else to say.
  std::string text() {
    flush();
    std::istringstream in(buffer_.str());
    std::vector<std::string> messages, warnings;
    std::string line;
    while (std::getline(in, line)) {
      while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
        line.pop_back();
      if (line.empty()) continue;
      const bool warning = line.rfind("Unsupported keyword", 0) == 0 ||
                           line.find("unsupported element type") != std::string::npos;
      auto& list = warning ? warnings : messages;
      if (std::find(list.begin(), list.end(), line) == list.end()) list.push_back(line);
    }
    std::string out;
    for (const std::string& m : messages.empty() ? warnings : messages) {
      if (!out.empty()) out += "; ";
      out += m;
      if (out.size() > 300) {
        out += " ...";
        break;
      }
    }
    return out;
  }

 private:
  static void flush() {
    omerr().flush();  // OpenMesh buffers up to '\n'
    omlog().flush();
  }
  std::ostringstream buffer_;
  std::streambuf* old_err_;
  std::streambuf* old_log_;
};

/// BaseImporter that records what the reader passes, verbatim: no dedup, no manifold checks.
/// Stops storing (and flags overflow) past `max_vertices` / `max_faces` so that a reader
/// looping on a bogus count cannot exhaust memory.
class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  using VertexHandle = OpenMesh::VertexHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using EdgeHandle = OpenMesh::EdgeHandle;
  using Vec2f = OpenMesh::Vec2f;
  using Vec3f = OpenMesh::Vec3f;
  using Vec3d = OpenMesh::Vec3d;
  using Vec3uc = OpenMesh::Vec3uc;
  using Vec4uc = OpenMesh::Vec4uc;
  using Vec4f = OpenMesh::Vec4f;
  using StatusInfo = OpenMesh::Attributes::StatusInfo;

  SoupImporter(Soup& soup, std::size_t max_vertices, std::size_t max_faces)
      : soup_(soup), max_vertices_(max_vertices), max_faces_(max_faces) {}

  bool overflow() const { return overflow_; }
  std::size_t vertex_calls() const { return n_vertices_; }
  std::size_t face_calls() const { return n_faces_; }

  VertexHandle add_vertex(const Vec3f& p) override { return record_vertex(Vec3(p[0], p[1], p[2])); }
  VertexHandle add_vertex(const Vec3d& p) override { return record_vertex(p); }
  VertexHandle add_vertex() override { return record_vertex(Vec3(0, 0, 0)); }
  void set_point(VertexHandle vh, const Vec3f& p) override {
    if (vh.idx() >= 0 && static_cast<std::size_t>(vh.idx()) < soup_.points.size())
      soup_.points[vh.idx()] = Vec3(p[0], p[1], p[2]);
  }
  FaceHandle add_face(const VHandles& indices) override {
    const int id = static_cast<int>(n_faces_++);
    if (n_faces_ > max_faces_) {
      overflow_ = true;
    } else {
      corners_.clear();
      for (const VertexHandle& vh : indices) corners_.push_back(vh.idx());
      soup_.add_face(corners_);
    }
    return FaceHandle(id);
  }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }  // unsupported
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }

  // Everything else a reader may pass (normals, colors, texture coordinates, status) is ignored.
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const Vec3f&) override {}
  void set_normal(VertexHandle, const Vec3d&) override {}
  void set_color(VertexHandle, const Vec3uc&) override {}
  void set_color(VertexHandle, const Vec4uc&) override {}
  void set_color(VertexHandle, const Vec3f&) override {}
  void set_color(VertexHandle, const Vec4f&) override {}
  void set_texcoord(VertexHandle, const Vec2f&) override {}
  void set_status(VertexHandle, const StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const Vec2f&) override {}
  void set_texcoord(VertexHandle, const Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const Vec3f&) override {}
  void set_status(HalfedgeHandle, const StatusInfo&) override {}
  void set_color(EdgeHandle, const Vec3uc&) override {}
  void set_color(EdgeHandle, const Vec4uc&) override {}
  void set_color(EdgeHandle, const Vec3f&) override {}
  void set_color(EdgeHandle, const Vec4f&) override {}
  void set_status(EdgeHandle, const StatusInfo&) override {}
  void set_normal(FaceHandle, const Vec3f&) override {}
  void set_normal(FaceHandle, const Vec3d&) override {}
  void set_color(FaceHandle, const Vec3uc&) override {}
  void set_color(FaceHandle, const Vec4uc&) override {}
  void set_color(FaceHandle, const Vec3f&) override {}
  void set_color(FaceHandle, const Vec4f&) override {}
  void set_status(FaceHandle, const StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  // reserve(): the default no-op. Header counts are not trusted for allocation.

  std::size_t n_vertices() const override { return n_vertices_; }
  std::size_t n_faces() const override { return n_faces_; }
  std::size_t n_edges() const override { return 0; }

 private:
  VertexHandle record_vertex(const Vec3& p) {
    const int id = static_cast<int>(n_vertices_++);
    if (n_vertices_ > max_vertices_)
      overflow_ = true;
    else
      soup_.points.push_back(p);
    return VertexHandle(id);
  }

  Soup& soup_;
  std::size_t max_vertices_, max_faces_;
  std::size_t n_vertices_ = 0, n_faces_ = 0;
  bool overflow_ = false;
  std::vector<int> corners_;
};

struct PlyHeader {
  struct Element {
    std::string name;
    long long count = 0;
    std::vector<std::string> properties;  // "list:NAME" for list properties
    /// Per property, in bytes: the list's count type (0 for a scalar) and the item (or
    /// scalar) type; -1 for a type name PLY does not define.
    std::vector<std::pair<int, int>> sizes;
  };
  std::string format;  // ascii, binary_little_endian, binary_big_endian
  std::vector<Element> elements;
  std::size_t body = 0;  // offset of the first byte after "end_header\n"
  int header_lines = 0;

  const Element* element(const std::string& name) const {
    for (const Element& e : elements)
      if (e.name == name) return &e;
    return nullptr;
  }
  long long count(const std::string& name) const {
    const Element* e = element(name);
    return e ? e->count : 0;
  }
};

/// Bytes of a PLY scalar type (both the PLY 1.0 names and the sized ones), -1 if unknown.
int ply_type_size(const std::string& type) {
  static const std::pair<const char*, int> sizes[] = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, size] : sizes)
    if (type == name) return size;
  return -1;
}

PlyHeader parse_ply_header(const std::string& path, const std::string& data) {
  PlyHeader h;
  LineReader lines(data);
  const char *b, *e;
  bool first = true;
  while (lines.next(b, e)) {
    std::istringstream in(std::string(b, e));
    std::string kw;
    in >> kw;
    if (first) {
      if (kw != "ply") fail(ErrorCode::parse, path, "not a PLY file (no 'ply' magic line)");
      first = false;
      continue;
    }
    if (kw == "format") {
      in >> h.format;
      if (h.format != "ascii" && h.format != "binary_little_endian" &&
          h.format != "binary_big_endian")
        fail(ErrorCode::parse, path, "unknown PLY format '" + h.format + "'");
    } else if (kw == "element") {
      PlyHeader::Element el;
      in >> el.name >> el.count;
      if (!in || el.count < 0)
        fail(ErrorCode::parse, path,
             "line " + std::to_string(lines.line()) + ": malformed PLY element line");
      h.elements.push_back(el);
    } else if (kw == "end_header") {
      h.body = static_cast<std::size_t>((e - data.data())) + (e < data.data() + data.size());
      h.header_lines = lines.line();
      if (h.format.empty()) fail(ErrorCode::parse, path, "PLY header has no 'format' line");
      return h;
    } else if (kw == "property") {
      std::string type, name;
      in >> type;
      std::pair<int, int> size{0, 0};
      if (type == "list") {
        std::string count_type, item_type;
        in >> count_type >> item_type;
        const int count_size = ply_type_size(count_type);
        size = {count_size > 0 ? count_size : -1, ply_type_size(item_type)};
        type = "list:";
      } else {
        size.second = ply_type_size(type);
        type.clear();
      }
      in >> name;
      if (!in || h.elements.empty())
        fail(ErrorCode::parse, path,
             "line " + std::to_string(lines.line()) + ": malformed PLY property line");
      h.elements.back().properties.push_back(type + name);
      h.elements.back().sizes.push_back(size);
    }
    // comment / obj_info: ignored.
  }
  fail(ErrorCode::parse, path, "PLY header has no 'end_header' (truncated?)");
}

/// OpenMesh's ascii PLY reader stops parsing at the first token that is not a number but still
/// reports success, with zeros and empty faces for the rest. Check every body token first.
void check_ascii_ply_body(const std::string& path, const std::string& data, const PlyHeader& h) {
  LineReader lines(data, h.body);
  const char *b, *e;
  long long element_line = 0;  // index of the non-empty body line (one element per line)
  while (lines.next(b, e)) {
    const char* p = skip_blanks(b, e);
    if (p == e) continue;
    while (p < e) {
      double x = 0;
      const char* tok = p;
      const bool number = parse_double(p, e, x);
      if (!number || !std::isfinite(x) || std::fabs(x) > std::numeric_limits<float>::max()) {
        const int line = h.header_lines + lines.line();
        // A number out of range on a vertex line: name the vertex.
        long long before = 0;
        for (const auto& el : h.elements) {
          if (element_line < before + el.count) {
            if (number && el.name == "vertex")
              fail(ErrorCode::invalid_input, path,
                   non_finite_message(static_cast<std::size_t>(element_line - before), line));
            break;
          }
          before += el.count;
        }
        fail(ErrorCode::parse, path,
             "line " + std::to_string(line) + ": " + quote_token(tok, e) +
                 " is not a finite number in single-precision range (ascii PLY body)");
      }
      p = skip_blanks(p, e);
    }
    ++element_line;
  }
}

/// OpenMesh's binary PLY reader does not check its reads: on a file that ends early it goes on
/// with values it never read (valgrind: branches on uninitialised memory), so what it returns
/// depends on the memory it had. Walk the body first: every element record, its scalar
/// properties by size and its lists by their counts, must lie inside the file. A property of a
/// type PLY does not define stops the walk (OpenMesh's reader then decides, as before).
void check_binary_ply_body(const std::string& path, const std::string& data, const PlyHeader& h) {
  const bool big = h.format == "binary_big_endian";
  const std::size_t size = data.size();
  std::size_t at = h.body;
  auto truncated = [&](const PlyHeader::Element& el, long long record) {
    fail(ErrorCode::parse, path,
         "cannot parse PLY file (truncated or malformed): the binary body ends in element '" +
             el.name + "' " + std::to_string(record) + " of " + std::to_string(el.count));
  };
  auto read_count = [&](int bytes) {  // an unsigned or signed count; only its size matters here
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      const auto byte = static_cast<unsigned char>(data[at + (big ? i : bytes - 1 - i)]);
      v = (v << 8) | byte;
    }
    return v;
  };
  for (const PlyHeader::Element& el : h.elements) {
    if (el.properties.empty()) continue;
    std::size_t fixed = 0;  // bytes of a record without lists
    bool lists = false;
    for (const auto& [count_bytes, item_bytes] : el.sizes) {
      if (count_bytes < 0 || item_bytes < 0) return;
      if (count_bytes > 0)
        lists = true;
      else
        fixed += static_cast<std::size_t>(item_bytes);
    }
    if (!lists) {
      const std::size_t left = size - at;
      if (static_cast<unsigned long long>(el.count) > left / fixed)
        truncated(el, static_cast<long long>(left / fixed));
      at += static_cast<std::size_t>(el.count) * fixed;
      continue;
    }
    for (long long record = 0; record < el.count; ++record)
      for (const auto& [count_bytes, item_bytes] : el.sizes) {
        if (count_bytes == 0) {
          if (size - at < static_cast<std::size_t>(item_bytes)) truncated(el, record);
          at += static_cast<std::size_t>(item_bytes);
          continue;
        }
        if (size - at < static_cast<std::size_t>(count_bytes)) truncated(el, record);
        const std::uint64_t n = read_count(count_bytes);
        at += static_cast<std::size_t>(count_bytes);
        if (n > (size - at) / static_cast<std::size_t>(item_bytes)) truncated(el, record);
        at += static_cast<std::size_t>(n) * static_cast<std::size_t>(item_bytes);
      }
  }
}

Soup read_ply(const std::string& path, const std::string& data) {
  const PlyHeader header = parse_ply_header(path, data);
  const long long nv = header.count("vertex"), nf = header.count("face");
  // What OpenMesh's reader needs, checked here for a clear message (otherwise it fails with
  // "Only vertex dimension 3 is supported" or silently reads no faces at all).
  auto has = [](const PlyHeader::Element* e, const std::string& property) {
    return e &&
           std::find(e->properties.begin(), e->properties.end(), property) != e->properties.end();
  };
  const PlyHeader::Element* vertex = header.element("vertex");
  if (nv > 0 && !(has(vertex, "x") && has(vertex, "y") && has(vertex, "z")))
    fail(ErrorCode::parse, path, "PLY vertex element has no x, y and z properties");
  const PlyHeader::Element* face = header.element("face");
  if (nf > 0 && !has(face, "list:vertex_indices") && !has(face, "list:vertex_index"))
    fail(ErrorCode::parse, path, "PLY face element has no 'vertex_indices' list property");
  if (header.format == "ascii")
    check_ascii_ply_body(path, data, header);
  else
    check_binary_ply_body(path, data, header);

  Soup soup;
  SoupImporter importer(soup, static_cast<std::size_t>(nv), static_cast<std::size_t>(nf));
  OpenMesh::IO::Options options;
  bool ok;
  std::string messages;
  {
    OpenMeshLogCapture capture;
    std::istringstream in(data, std::ios::in | std::ios::binary);
    ok = OpenMesh::IO::IOManager().read(in, ".ply", importer, options);
    messages = capture.text();
  }
  if (!ok)
    fail(ErrorCode::parse, path,
         "cannot parse PLY file (truncated or malformed)" +
             (messages.empty() ? std::string() : ": " + messages));
  if (importer.overflow() || importer.vertex_calls() != static_cast<std::size_t>(nv) ||
      importer.face_calls() != static_cast<std::size_t>(nf))
    fail(ErrorCode::parse, path,
         "truncated PLY file: header declares " + std::to_string(nv) + " vertices and " +
             std::to_string(nf) + " faces, read " + std::to_string(importer.vertex_calls()) +
             " vertices and " + std::to_string(importer.face_calls()) + " faces");
  return soup;
}

// ------------------------------------------------------------------------------------------
// Writing
// ------------------------------------------------------------------------------------------

void append_double(std::string& out, double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip
  out.append(buf, r.ptr);
}

void append_int(std::string& out, long long x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

/// One output triangle: the input face it belongs to, its input corners in fan order and the
/// mesh face (invalid for a face that repair skipped).
struct OutputTriangle {
  std::size_t input_face;
  int corners[3];
  OpenMesh::FaceHandle face;
};

/// Calls `fn` for every output triangle in output order: input faces in order, each as its fan
/// triangles (v0, v_{i+1}, v_{i+2}). Faces with fewer than 3 corners produce no triangle.
template <class Fn>
void for_each_output_triangle(const std::string& path, const Soup& soup, Mesh& mesh,
                              const std::vector<int>& first_triangle, Fn&& fn) {
  if (first_triangle.size() != soup.n_faces())
    fail(ErrorCode::internal, path,
         "first_triangle has " + std::to_string(first_triangle.size()) + " entries for " +
             std::to_string(soup.n_faces()) + " input faces");
  auto origin = face_origin(mesh);
  const int n_mesh_faces = static_cast<int>(mesh.n_faces());
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    const int d = soup.degree(f);
    for (int i = 0; i + 2 < d; ++i) {
      OutputTriangle t{f, {v[0], v[i + 1], v[i + 2]}, OpenMesh::FaceHandle()};
      if (first_triangle[f] >= 0) {
        const int mf = first_triangle[f] + i;
        if (mf >= n_mesh_faces || origin[OpenMesh::FaceHandle(mf)] != static_cast<int>(f))
          fail(ErrorCode::internal, path,
               "mesh face " + std::to_string(mf) + " does not come from input face " +
                   std::to_string(f));
        t.face = OpenMesh::FaceHandle(mf);
      }
      fn(t);
    }
  }
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Public API
// ------------------------------------------------------------------------------------------

Soup read_soup(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    fail(ErrorCode::io, path,
         "unsupported format '" + fs::path(path).extension().string() +
             "' (expected .obj, .off, .ply or .stl)");
  return read_soup_from_memory(read_file(path), ext.substr(1), path);
}

Soup read_soup_from_memory(const std::string& data, const std::string& format,
                           const std::string& name) {
  std::string ext = lower(format);
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  if (ext != "obj" && ext != "off" && ext != "ply" && ext != "stl")
    fail(ErrorCode::invalid_option, name,
         "unsupported format '" + format + "' (expected obj, off, ply or stl)");
  if (data.empty()) fail(ErrorCode::parse, name, "file is empty");
  Soup soup;
  if (ext == "obj")
    soup = read_obj(name, data);
  else if (ext == "off")
    soup = read_off(name, data);
  else if (ext == "ply")
    soup = read_ply(name, data);
  else
    soup = read_stl(name, data);
  validate_soup(name, soup);
  return soup;
}

UvMesh read_uv_obj(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext != ".obj")
    fail(ErrorCode::io, path,
         "unsupported format '" + fs::path(path).extension().string() +
             "' for a UV mesh (expected .obj)");
  const std::string data = read_file(path);
  ObjTexcoords tex;
  Soup soup = read_obj(path, data, &tex);
  UvMesh out;
  out.points = std::move(soup.points);
  out.uvs = std::move(tex.uvs);
  for (std::size_t f = 0; f < soup.n_faces(); ++f) {
    const int* v = soup.face(f);
    const int* t = tex.corner_uv.data() + soup.face_offsets[f];
    for (int i = 1; i + 1 < soup.degree(f); ++i) {  // fan (v0, vi, vi+1), as everywhere else
      out.triangles.push_back({v[0], v[i], v[i + 1]});
      out.uv_triangles.push_back({t[0], t[i], t[i + 1]});
      out.region.push_back(-1);
    }
  }
  return out;
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp-" + std::to_string(static_cast<long long>(::getpid()));
  auto failure = [&](const std::string& why) {
    std::remove(tmp.c_str());
    fail(ErrorCode::io, path, "cannot write (" + why + ")");
  };
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) failure("cannot create '" + tmp + "': " + std::strerror(errno));
  try {
    write(out);
  } catch (...) {
    out.close();
    std::remove(tmp.c_str());
    throw;
  }
  out.flush();
  if (!out) failure("write error on '" + tmp + "'");
  out.close();
  if (out.fail()) failure("cannot close '" + tmp + "'");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    failure("cannot rename '" + tmp + "': " + std::strerror(errno));
}

UvMesh make_uv_mesh(const Soup& soup, Mesh& mesh, const std::vector<int>& first_triangle) {
  const std::string path = "UV mesh";
  auto uv = halfedge_uv(mesh);
  auto vorigin = vertex_origin(mesh);
  auto region = face_region(mesh);

  // The vt index of every output corner, deduplicated per (mesh vertex, exact UV bits) and
  // numbered in order of first use. -1 marks a corner of a skipped face (the shared vt 0 0).
  struct Key {
    int vertex;
    std::uint64_t u, v;
    bool operator==(const Key& o) const { return vertex == o.vertex && u == o.u && v == o.v; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = std::uint64_t(k.vertex) * 0x9E3779B97F4A7C15ull;
      h ^= k.u + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
      h ^= k.v + 0x8CB92BA72F3D8DD7ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  UvMesh out;
  out.points = soup.points;
  std::unordered_map<Key, int, KeyHash> vt_of;
  bool needs_zero_vt = false;
  vt_of.reserve(mesh.n_vertices() + mesh.n_vertices() / 4);
  out.triangles.reserve(mesh.n_faces());
  out.uv_triangles.reserve(mesh.n_faces());
  out.region.reserve(mesh.n_faces());
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    std::array<int, 3> corners{}, vts{};
    for (int k = 0; k < 3; ++k) {
      const int c = t.corners[k];
      corners[k] = c;
      if (!t.face.is_valid()) {
        needs_zero_vt = true;
        vts[k] = -1;
        continue;
      }
      OpenMesh::HalfedgeHandle found;
      for (OpenMesh::HalfedgeHandle h : mesh.fh_range(t.face))
        if (vorigin[mesh.to_vertex_handle(h)] == c) found = h;
      if (!found.is_valid())
        fail(ErrorCode::internal, path,
             "mesh face " + std::to_string(t.face.idx()) + " has no corner from input vertex " +
                 std::to_string(c));
      const Vec2 p = uv[found];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
        fail(ErrorCode::internal, path,
             "non-finite UV at mesh face " + std::to_string(t.face.idx()));
      Key key{mesh.to_vertex_handle(found).idx(), 0, 0};
      std::memcpy(&key.u, &p[0], sizeof key.u);
      std::memcpy(&key.v, &p[1], sizeof key.v);
      auto it = vt_of.emplace(key, static_cast<int>(out.uvs.size())).first;
      if (it->second == static_cast<int>(out.uvs.size())) out.uvs.push_back(p);
      vts[k] = it->second;
    }
    out.triangles.push_back(corners);
    out.uv_triangles.push_back(vts);
    out.region.push_back(t.face.is_valid() ? region[t.face] : -1);
  });
  if (needs_zero_vt) {
    const int zero_vt = static_cast<int>(out.uvs.size());
    out.uvs.push_back(Vec2(0.0, 0.0));
    for (auto& t : out.uv_triangles)
      for (int& c : t)
        if (c < 0) c = zero_vt;
  }
  return out;
}

void write_uv_obj(const std::string& path, const UvMesh& m) {
  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf;
    buf.reserve(1 << 20);
    auto drain = [&](bool force) {
      if (force || buf.size() > (1u << 20)) {
        out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        buf.clear();
      }
    };
    buf += "# diskify\n";
    for (const Vec3& p : m.points) {
      buf += "v ";
      append_double(buf, p[0]);
      buf += ' ';
      append_double(buf, p[1]);
      buf += ' ';
      append_double(buf, p[2]);
      buf += '\n';
      drain(false);
    }
    for (const Vec2& t : m.uvs) {
      buf += "vt ";
      append_double(buf, t[0]);
      buf += ' ';
      append_double(buf, t[1]);
      buf += '\n';
      drain(false);
    }
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      buf += 'f';
      for (int k = 0; k < 3; ++k) {
        buf += ' ';
        append_int(buf, m.triangles[i][k] + 1);
        buf += '/';
        append_int(buf, m.uv_triangles[i][k] + 1);
      }
      buf += '\n';
      drain(false);
    }
    drain(true);
  });
}

void write_uv_obj(const std::string& path, const Soup& soup, Mesh& mesh,
                  const std::vector<int>& first_triangle) {
  write_uv_obj(path, make_uv_mesh(soup, mesh, first_triangle));
}

void write_cut_polylines(const std::string& path, const Soup& soup, Mesh& mesh) {
  auto cut = edge_cut(mesh);
  auto origin = vertex_origin(mesh);
  std::vector<std::pair<int, int>> edges;
  for (auto e : mesh.edges()) {
    if (!cut[e]) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const int a = origin[mesh.from_vertex_handle(h)], b = origin[mesh.to_vertex_handle(h)];
    edges.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int> local(soup.n_vertices(), -1), used;
  for (auto& [a, b] : edges)
    for (int v : {a, b})
      if (local[v] < 0) {
        local[v] = static_cast<int>(used.size());
        used.push_back(v);
      }
  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf = "# diskify cut network: " + std::to_string(edges.size()) + " edges\n";
    for (int v : used) {
      const Vec3& p = soup.points[v];
      buf += "v ";
      append_double(buf, p[0]);
      buf += ' ';
      append_double(buf, p[1]);
      buf += ' ';
      append_double(buf, p[2]);
      buf += '\n';
    }
    for (auto& [a, b] : edges) {
      buf += "l ";
      append_int(buf, local[a] + 1);
      buf += ' ';
      append_int(buf, local[b] + 1);
      buf += '\n';
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  });
}

void write_region_ids(const std::string& path, const Soup& soup, Mesh& mesh,
                      const std::vector<int>& first_triangle) {
  auto region = face_region(mesh);
  std::string buf;
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    append_int(buf, t.face.is_valid() ? region[t.face] : -1);
    buf += '\n';
  });
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  });
}

void write_region_ply(const std::string& path, const Soup& soup, Mesh& mesh,
                      const std::vector<int>& first_triangle) {
  auto region = face_region(mesh);
  std::string faces;
  std::size_t n_faces = 0;
  for_each_output_triangle(path, soup, mesh, first_triangle, [&](const OutputTriangle& t) {
    const int r = t.face.is_valid() ? region[t.face] : -1;
    std::uint8_t rgb[3];
    region_color(r, rgb);
    faces += '3';
    for (int c : t.corners) {
      faces += ' ';
      append_int(faces, c);
    }
    for (std::uint8_t c : rgb) {
      faces += ' ';
      append_int(faces, c);
    }
    faces += ' ';
    append_int(faces, r);
    faces += '\n';
    ++n_faces;
  });
  write_file_atomically(path, [&](std::ostream& out) {
    std::string buf =
        "ply\nformat ascii 1.0\ncomment diskify\nelement vertex " +
        std::to_string(soup.n_vertices()) +
        "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
        std::to_string(n_faces) +
        "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
        "property uchar blue\nproperty int region\nend_header\n";
    for (const Vec3& p : soup.points) {
      append_double(buf, p[0]);
      buf += ' ';
      append_double(buf, p[1]);
      buf += ' ';
      append_double(buf, p[2]);
      buf += '\n';
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    out.write(faces.data(), static_cast<std::streamsize>(faces.size()));
  });
}

void region_color(int region, std::uint8_t rgb[3]) {
  if (region < 0) {
    rgb[0] = rgb[1] = rgb[2] = 128;  // unassigned / skipped: gray
    return;
  }
  // Golden-ratio walk on the hue circle; saturation and value alternate a little so that
  // regions whose hues happen to be close still differ.
  const double golden = 0.618033988749894848;
  double hue = std::fmod(0.11 + golden * static_cast<double>(region), 1.0);
  const double s = (region % 2 == 0) ? 0.70 : 0.55;
  const double v = (region % 3 == 0) ? 0.95 : 0.80;
  hue *= 6.0;
  const int sector = static_cast<int>(hue) % 6;
  const double frac = hue - std::floor(hue);
  const double p = v * (1 - s), q = v * (1 - s * frac), t = v * (1 - s * (1 - frac));
  const double rgbf[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  const double* c = rgbf[sector];
  auto to_byte = [](double x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0));
  };
  for (int k = 0; k < 3; ++k) rgb[k] = to_byte(c[k]);
}

}  // namespace diskify
