// The PLY reader (ascii and binary, either byte order, any elements and properties): the header
// line by line, then the body record by record as the header declares it.
//
// Why our own (OpenMesh 9.0 on Debian 12, read and fuzzed): OpenMesh's PLY reader reads the
// header as a stream of words, not lines, so "element" or "property" inside an obj_info line
// declares one, and a format version or an element count that is not a number (or above 2^32)
// leaves the stream failed and the header loop never ends, its log growing until memory runs
// out. It reads an ascii list count as unsigned and then stores that many indices without
// looking for the end of the file, so a face "-1 0 1 2" or "4000000000 0 1 2" allocates
// gigabytes. It skips one value for a list it does not know (any list but vertex_indices and
// texcoord), forgets the face properties declared before vertex_indices, stops at the first
// ascii token that is not a number yet reports success (zeros after it), reads on past the end
// of a binary body, and hands coordinates over as float even for `double` properties. Diskify
// read PLY through it until fuzz_ply found the first of these (issue 13).
//
// Here: every property is read as its declared type, `float` coordinates as float and `double`
// ones exactly; elements other than vertex and face are walked and skipped; the vertex_indices
// (or vertex_index) list of every face is kept verbatim; every read is checked against the end of
// the data before anything is stored, and nothing is reserved from a declared count, so a header
// that declares billions of elements fails as soon as the data runs out. Errors name the file
// and the line (ascii) or the element and record (binary) and the cause.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io/detail.hpp"

namespace diskify::io_detail {
namespace {

enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

/// The type of a PLY type name (PLY 1.0 names and the sized ones); false for another word.
bool ply_type(const std::string& name, PlyType& type) {
  static const std::pair<const char*, PlyType> types[] = {
      {"char", PlyType::int8},      {"int8", PlyType::int8},       {"uchar", PlyType::uint8},
      {"uint8", PlyType::uint8},    {"short", PlyType::int16},     {"int16", PlyType::int16},
      {"ushort", PlyType::uint16},  {"uint16", PlyType::uint16},   {"int", PlyType::int32},
      {"int32", PlyType::int32},    {"uint", PlyType::uint32},     {"uint32", PlyType::uint32},
      {"float", PlyType::float32},  {"float32", PlyType::float32}, {"double", PlyType::float64},
      {"float64", PlyType::float64}};
  for (const auto& [n, t] : types)
    if (name == n) {
      type = t;
      return true;
    }
  return false;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::int8:
    case PlyType::uint8:
      return 1;
    case PlyType::int16:
    case PlyType::uint16:
      return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32:
      return 4;
    case PlyType::float64:
      return 8;
  }
  return 0;
}

bool is_integer(PlyType t) {
  return t != PlyType::float32 && t != PlyType::float64;
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::uint8;  ///< lists only
  PlyType type = PlyType::float32;      ///< the scalar's, or the list items'
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  /// Index of the scalar property `name`, or of the list `name` (list = true); -1 if none.
  int find(const std::string& property, bool list) const {
    for (std::size_t i = 0; i < properties.size(); ++i)
      if (properties[i].name == property && properties[i].list == list) return int(i);
    return -1;
  }
};

struct PlyHeader {
  enum class Format { none, ascii, little_endian, big_endian };
  Format format = Format::none;
  std::vector<PlyElement> elements;
  std::size_t body = 0;  ///< offset of the first byte after the end_header line
  int lines = 0;         ///< lines of the header, end_header included

  const PlyElement* element(const std::string& name) const {
    for (const PlyElement& e : elements)
      if (e.name == name) return &e;
    return nullptr;
  }
  std::uint64_t count(const std::string& name) const {
    const PlyElement* e = element(name);
    return e ? e->count : 0;
  }
};

/// The words of one header line.
std::vector<std::string> words(const char* b, const char* e) {
  std::vector<std::string> out;
  for (const char* p = skip_blanks(b, e); p < e; p = skip_blanks(p, e)) {
    const char* q = p;
    while (q < e && !is_space(*q)) ++q;
    out.emplace_back(p, q);
    p = q;
  }
  return out;
}

PlyHeader parse_header(const std::string& path, const std::string& data) {
  PlyHeader h;
  LineReader lines(data);
  const char *b, *e;
  if (!lines.next(b, e) || words(b, e).empty() || words(b, e)[0] != "ply")
    fail(ErrorCode::parse, path, "not a PLY file (no 'ply' magic line)");
  while (lines.next(b, e)) {
    const std::vector<std::string> w = words(b, e);
    const std::string at = "line " + std::to_string(lines.line()) + ": ";
    if (w.empty()) continue;
    if (w[0] == "format") {
      if (w.size() < 2) fail(ErrorCode::parse, path, at + "malformed PLY format line");
      if (w[1] == "ascii")
        h.format = PlyHeader::Format::ascii;
      else if (w[1] == "binary_little_endian")
        h.format = PlyHeader::Format::little_endian;
      else if (w[1] == "binary_big_endian")
        h.format = PlyHeader::Format::big_endian;
      else
        fail(ErrorCode::parse, path, "unknown PLY format '" + w[1].substr(0, 40) + "'");
    } else if (w[0] == "element") {
      PlyElement el;
      const char* first = w.size() >= 3 ? w[2].data() : nullptr;
      const char* last = first ? first + w[2].size() : nullptr;
      if (!first || std::from_chars(first, last, el.count).ptr != last)
        fail(ErrorCode::parse, path, at + "malformed PLY element line");
      el.name = w[1];
      if ((el.name == "vertex" || el.name == "face") && h.element(el.name))
        fail(ErrorCode::parse, path, at + "a second PLY element '" + el.name + "'");
      h.elements.push_back(el);
    } else if (w[0] == "property") {
      PlyProperty p;
      bool ok = !h.elements.empty() && w.size() >= 3;
      if (ok && w[1] == "list") {
        p.list = true;
        ok = w.size() >= 5;
        if (ok && !(ply_type(w[2], p.count_type) && ply_type(w[3], p.type)))
          fail(ErrorCode::parse, path,
               at + "unknown PLY type in '" + w[2].substr(0, 40) + " " + w[3].substr(0, 40) + "'");
        if (ok && !is_integer(p.count_type))
          fail(ErrorCode::parse, path, at + "a PLY list count of type '" + w[2] + "'");
        if (ok) p.name = w[4];
      } else if (ok) {
        if (!ply_type(w[1], p.type))
          fail(ErrorCode::parse, path, at + "unknown PLY type '" + w[1].substr(0, 40) + "'");
        p.name = w[2];
      }
      if (!ok) fail(ErrorCode::parse, path, at + "malformed PLY property line");
      h.elements.back().properties.push_back(p);
    } else if (w[0] == "end_header") {
      h.body = static_cast<std::size_t>(e - data.data()) + (e < data.data() + data.size());
      h.lines = lines.line();
      if (h.format == PlyHeader::Format::none)
        fail(ErrorCode::parse, path, "PLY header has no 'format' line");
      return h;
    }
    // comment, obj_info and any other line: ignored.
  }
  fail(ErrorCode::parse, path, "PLY header has no 'end_header' (truncated?)");
}

/// The ascii body as words, with their line numbers.
class AsciiBody {
 public:
  AsciiBody(const std::string& path, const std::string& data, const PlyHeader& h)
      : path_(path),
        p_(data.data() + h.body),
        end_(data.data() + data.size()),
        line_(h.lines + 1) {}

  /// The next word, false at the end of the data.
  bool next(const char*& b, const char*& e) {
    while (p_ < end_ && (is_space(*p_) || *p_ == '\n')) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    if (p_ == end_) return false;
    b = p_;
    while (p_ < end_ && !is_space(*p_) && *p_ != '\n') ++p_;
    e = p_;
    return true;
  }
  int line() const { return line_; }

  /// The word [b, e) as a number; any other word is an error.
  double number(const char* b, const char* e) const {
    double x = 0.0;
    const char* p = b;
    if (!parse_double(p, e, x) || p != e)
      fail(ErrorCode::parse, path_,
           "line " + std::to_string(line_) + ": " + quote_token(b, e) +
               " is not a finite number (ascii PLY body)");
    return x;
  }
  /// The word [b, e) as an integer (a count or an index).
  long long integer(const char* b, const char* e) const {
    long long n = 0;
    const char* p = b;
    if (!parse_int(p, e, n) || p != e) {
      number(b, e);  // not a number at all: that error
      fail(ErrorCode::parse, path_,
           "line " + std::to_string(line_) + ": " + quote_token(b, e) +
               " is not an integer (ascii PLY body)");
    }
    return n;
  }

 private:
  const std::string& path_;
  const char* p_;
  const char* end_;
  int line_;
};

/// A scalar of a binary body, in the file's byte order.
double binary_value(const char* p, PlyType t, bool big) {
  unsigned char bytes[8];
  const std::size_t n = type_size(t);
  for (std::size_t i = 0; i < n; ++i) bytes[i] = static_cast<unsigned char>(p[big ? n - 1 - i : i]);
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the binary PLY reader assumes it");
  switch (t) {
    case PlyType::int8:
      return static_cast<double>(static_cast<std::int8_t>(bytes[0]));
    case PlyType::uint8:
      return static_cast<double>(bytes[0]);
    case PlyType::int16: {
      std::int16_t v;
      std::memcpy(&v, bytes, 2);
      return v;
    }
    case PlyType::uint16: {
      std::uint16_t v;
      std::memcpy(&v, bytes, 2);
      return v;
    }
    case PlyType::int32: {
      std::int32_t v;
      std::memcpy(&v, bytes, 4);
      return v;
    }
    case PlyType::uint32: {
      std::uint32_t v;
      std::memcpy(&v, bytes, 4);
      return v;
    }
    case PlyType::float32: {
      float v;
      std::memcpy(&v, bytes, 4);
      return static_cast<double>(v);
    }
    case PlyType::float64: {
      double v;
      std::memcpy(&v, bytes, 8);
      return v;
    }
  }
  return 0.0;
}

/// What the body walk keeps: which element is which, and where x, y, z and the face list are.
struct Layout {
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  int xyz[3] = {-1, -1, -1};
  int corners = -1;  ///< the face element's vertex_indices (or vertex_index) list
};

Layout layout(const std::string& path, const PlyHeader& h) {
  Layout l;
  l.vertex = h.element("vertex");
  l.face = h.element("face");
  if (l.vertex) {
    const char* names[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) l.xyz[k] = l.vertex->find(names[k], false);
  }
  if (h.count("vertex") > 0 && (l.xyz[0] < 0 || l.xyz[1] < 0 || l.xyz[2] < 0))
    fail(ErrorCode::parse, path, "PLY vertex element has no x, y and z properties");
  if (l.face) {
    l.corners = l.face->find("vertex_indices", true);
    if (l.corners < 0) l.corners = l.face->find("vertex_index", true);
  }
  if (h.count("face") > 0) {
    if (l.corners < 0)
      fail(ErrorCode::parse, path, "PLY face element has no 'vertex_indices' list property");
    if (!is_integer(l.face->properties[std::size_t(l.corners)].type))
      fail(ErrorCode::parse, path,
           "PLY face list '" + l.face->properties[std::size_t(l.corners)].name +
               "' does not hold integers");
  }
  return l;
}

/// Appends one corner index to the soup, or fails for a value no vertex can have.
void add_corner(const std::string& path, Soup& soup, std::size_t face, long long index,
                std::uint64_t vertices) {
  if (index < 0)
    fail(ErrorCode::invalid_input, path,
         "face " + std::to_string(face) + " has a negative vertex index " + std::to_string(index));
  if (static_cast<unsigned long long>(index) >= vertices || index > std::numeric_limits<int>::max())
    fail(ErrorCode::invalid_input, path,
         "face " + std::to_string(face) + " references vertex " + std::to_string(index) +
             " but the file has only " + std::to_string(vertices) + " vertices");
  soup.face_indices.push_back(static_cast<int>(index));
}

/// A `float` property holds the float nearest the written number (+-inf beyond float's range).
double as_float(double x) {
  if (!(std::fabs(x) <= double(std::numeric_limits<float>::max())))
    return std::isnan(x) ? x : std::copysign(std::numeric_limits<double>::infinity(), x);
  return double(static_cast<float>(x));
}

Soup read_ascii(const std::string& path, const std::string& data, const PlyHeader& h,
                const Layout& l) {
  Soup soup;
  AsciiBody body(path, data, h);
  const std::uint64_t nv = h.count("vertex"), nf = h.count("face");
  auto truncated = [&]() {
    fail(ErrorCode::parse, path,
         "truncated PLY file: header declares " + std::to_string(nv) + " vertices and " +
             std::to_string(nf) + " faces, read " + std::to_string(soup.n_vertices()) +
             " vertices and " + std::to_string(soup.n_faces()) + " faces");
  };
  const char *b, *e;
  for (const PlyElement& el : h.elements) {
    if (el.properties.empty()) continue;  // records of no values: nothing to read, any count
    const bool is_vertex = &el == l.vertex, is_face = &el == l.face;
    for (std::uint64_t r = 0; r < el.count; ++r) {
      Vec3 point(0, 0, 0);
      for (std::size_t i = 0; i < el.properties.size(); ++i) {
        const PlyProperty& p = el.properties[i];
        if (!body.next(b, e)) truncated();
        if (!p.list) {
          const double x = body.number(b, e);
          if (is_vertex)
            for (int k = 0; k < 3; ++k)
              if (int(i) == l.xyz[k]) {
                point[k] = p.type == PlyType::float32 ? as_float(x) : x;
                if (!std::isfinite(point[k]))
                  fail(ErrorCode::invalid_input, path,
                       non_finite_message(soup.n_vertices(), body.line()));
              }
          continue;
        }
        const long long n = body.integer(b, e);
        if (n < 0)
          fail(ErrorCode::parse, path,
               "line " + std::to_string(body.line()) + ": a list of " + std::to_string(n) +
                   " items (ascii PLY body)");
        const bool corners = is_face && int(i) == l.corners;
        for (long long k = 0; k < n; ++k) {
          if (!body.next(b, e)) truncated();
          if (corners)
            add_corner(path, soup, soup.n_faces(), body.integer(b, e), nv);
          else
            body.number(b, e);
        }
      }
      if (is_vertex) soup.points.push_back(point);
      if (is_face) soup.face_offsets.push_back(static_cast<int>(soup.face_indices.size()));
    }
  }
  return soup;
}

Soup read_binary(const std::string& path, const std::string& data, const PlyHeader& h,
                 const Layout& l) {
  Soup soup;
  const bool big = h.format == PlyHeader::Format::big_endian;
  const std::uint64_t nv = h.count("vertex");
  const char* const base = data.data();
  const std::size_t size = data.size();
  std::size_t at = h.body;
  auto truncated = [&](const PlyElement& el, std::uint64_t record) {
    fail(ErrorCode::parse, path,
         "cannot parse PLY file (truncated or malformed): the binary body ends in element '" +
             el.name + "' " + std::to_string(record) + " of " + std::to_string(el.count));
  };
  for (const PlyElement& el : h.elements) {
    if (el.properties.empty()) continue;  // records of no bytes: nothing to read, any count
    const bool is_vertex = &el == l.vertex, is_face = &el == l.face;
    std::size_t fixed = 0;  // bytes of a record, when it has no lists
    bool lists = false;
    for (const PlyProperty& p : el.properties) {
      lists = lists || p.list;
      fixed += p.list ? 0 : type_size(p.type);
    }
    if (!lists && el.count > (size - at) / fixed) truncated(el, (size - at) / fixed);
    if (!lists && !is_vertex) {  // nothing to keep: skip it whole
      at += static_cast<std::size_t>(el.count) * fixed;
      continue;
    }
    for (std::uint64_t r = 0; r < el.count; ++r) {
      Vec3 point(0, 0, 0);
      for (std::size_t i = 0; i < el.properties.size(); ++i) {
        const PlyProperty& p = el.properties[i];
        if (!p.list) {
          const std::size_t s = type_size(p.type);
          if (size - at < s) truncated(el, r);
          if (is_vertex)
            for (int k = 0; k < 3; ++k)
              if (int(i) == l.xyz[k]) point[k] = binary_value(base + at, p.type, big);
          at += s;
          continue;
        }
        const std::size_t cs = type_size(p.count_type), s = type_size(p.type);
        if (size - at < cs) truncated(el, r);
        const double n = binary_value(base + at, p.count_type, big);
        at += cs;
        if (n < 0.0)
          fail(ErrorCode::parse, path,
               "cannot parse PLY file (truncated or malformed): element '" + el.name + "' " +
                   std::to_string(r) + " has a list of " +
                   std::to_string(static_cast<long long>(n)) + " items");
        if (n > static_cast<double>((size - at) / s)) truncated(el, r);
        const std::size_t items = static_cast<std::size_t>(n);
        if (is_face && int(i) == l.corners)
          for (std::size_t k = 0; k < items; ++k)
            add_corner(path, soup, soup.n_faces(),
                       static_cast<long long>(binary_value(base + at + k * s, p.type, big)), nv);
        at += items * s;
      }
      if (is_vertex) soup.points.push_back(point);
      if (is_face) soup.face_offsets.push_back(static_cast<int>(soup.face_indices.size()));
    }
  }
  return soup;
}

}  // namespace

Soup read_ply(const std::string& path, const std::string& data) {
  const PlyHeader header = parse_header(path, data);
  const Layout l = layout(path, header);
  return header.format == PlyHeader::Format::ascii ? read_ascii(path, data, header, l)
                                                   : read_binary(path, data, header, l);
}

}  // namespace diskify::io_detail
