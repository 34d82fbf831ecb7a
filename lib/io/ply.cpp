// The PLY reader (ascii and binary, any endianness, extra elements): OpenMesh's PLY reader,
// through IOManager().read() and our own BaseImporter (SoupImporter) that records every vertex
// and every face verbatim.
//
// Why OpenMesh's reader here (measured on OpenMesh 9.0, Debian 12): it passes faces exactly as
// stored (repeated and out-of-range indices included) and reports binary truncation. Around it
// we parse the header counts ourselves (a truncated ascii body can still "succeed" with fewer
// elements) and scan an ascii body for tokens that are not finite numbers: on "nan" OpenMesh's
// ascii reader silently turns the rest of the file into zeros and empty faces and still returns
// true. OpenMesh delivers PLY coordinates as float (BaseImporter::set_point takes a Vec3f), so a
// PLY with `double` coordinates is rounded to float.

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "detail/streams.hpp"
#include "io/detail.hpp"

namespace diskify::io_detail {
namespace {

/// Captures what OpenMesh prints (reader diagnostics go to omerr / omlog, which forward to
/// std::cerr / std::clog) while alive, by swapping the stream buffers of std::cerr and
/// std::clog. (Re-connecting OpenMesh's multiplexed streams instead would leak: its
/// mostream::disconnect never frees the target it allocated in connect.) These streams are
/// process-global: holds detail::standard_streams_mutex() while alive.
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
  std::lock_guard<std::mutex> lock_{detail::standard_streams_mutex()};  // first in, last out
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

}  // namespace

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

}  // namespace diskify::io_detail
