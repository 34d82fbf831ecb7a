// Writes the fuzzers' seed corpora from the test fixtures (tests/fixtures.hpp): every fixture in
// every format and its variants (OBJ with texture coordinates, normals, quads and relative
// indices; OFF with comments and colors; ascii PLY and binary PLY in both byte orders with
// several property types and an extra element; ascii and binary STL), one folder per target.
// The pipeline corpus holds the fixtures within the pipeline's size bound, each behind a
// selector byte (fuzz_checks.hpp). Deterministic: the same files on every run.
// Usage: make_seeds OUTDIR   (writes OUTDIR/{obj,off,ply,stl,pipeline}/...)
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fixtures.hpp"
#include "fuzz_checks.hpp"

namespace {

namespace fs = std::filesystem;
using diskify::Soup;

std::string number(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

std::string obj(const Soup& s, bool uvs, bool quads_as_is, bool relative) {
  std::ostringstream o;
  o << "# fixture\no object\n";
  for (const auto& p : s.points)
    o << "v " << number(p[0]) << " " << number(p[1]) << " " << number(p[2]) << "\n";
  if (uvs) {
    for (const auto& p : s.points) o << "vt " << number(p[0]) << " " << number(p[1]) << "\n";
    o << "vn 0 0 1\n";
  }
  o << "g group\nusemtl m\ns 1\n";
  const int nv = static_cast<int>(s.n_vertices());
  for (std::size_t f = 0; f < s.n_faces(); ++f) {
    o << "f";
    (void)quads_as_is;
    for (int k = 0; k < s.degree(f); ++k) {
      const int i = s.face(f)[k];
      const int written = relative ? i - nv : i + 1;
      o << " " << written;
      if (uvs) o << "/" << written << "/1";
    }
    o << "\n";
  }
  return o.str();
}

std::string off(const Soup& s, bool comments, bool colors) {
  std::ostringstream o;
  o << (colors ? "COFF\n" : "OFF\n");
  if (comments) o << "# a comment\n\n";
  o << s.n_vertices() << " " << s.n_faces() << " 0\n";
  for (const auto& p : s.points) {
    o << number(p[0]) << " " << number(p[1]) << " " << number(p[2]);
    if (colors) o << " 0.5 0.5 0.5 1";
    o << "\n";
  }
  for (std::size_t f = 0; f < s.n_faces(); ++f) {
    o << s.degree(f);
    for (int k = 0; k < s.degree(f); ++k) o << " " << s.face(f)[k];
    if (colors) o << " 255 0 0";
    o << (comments && f == 0 ? " # first face\n" : "\n");
  }
  return o.str();
}

/// A binary value of a PLY scalar type, in the given byte order.
void put(std::string& out, const std::string& type, double value, bool big_endian) {
  unsigned char bytes[8];
  std::size_t n = 0;
  auto store = [&](const void* p, std::size_t size) {
    std::memcpy(bytes, p, size);
    n = size;
  };
  if (type == "float") {
    const float v = static_cast<float>(value);
    store(&v, 4);
  } else if (type == "double") {
    store(&value, 8);
  } else if (type == "uchar" || type == "uint8") {
    const std::uint8_t v = static_cast<std::uint8_t>(value);
    store(&v, 1);
  } else if (type == "ushort") {
    const std::uint16_t v = static_cast<std::uint16_t>(value);
    store(&v, 2);
  } else if (type == "int" || type == "int32") {
    const std::int32_t v = static_cast<std::int32_t>(value);
    store(&v, 4);
  } else {  // uint
    const std::uint32_t v = static_cast<std::uint32_t>(value);
    store(&v, 4);
  }
  if (big_endian)
    for (std::size_t i = 0; i < n; ++i) out += static_cast<char>(bytes[n - 1 - i]);
  else
    out.append(reinterpret_cast<const char*>(bytes), n);
}

struct PlyStyle {
  std::string format;  // ascii, binary_little_endian, binary_big_endian
  std::string coordinate, count, index;
  bool extras;  // a normal and a color per vertex, an extra element after the faces
};

std::string ply(const Soup& s, const PlyStyle& st) {
  std::string o = "ply\nformat " + st.format + " 1.0\ncomment fixture\n";
  o += "element vertex " + std::to_string(s.n_vertices()) + "\n";
  for (const char* c : {"x", "y", "z"}) o += "property " + st.coordinate + " " + c + "\n";
  if (st.extras) o += "property float nx\nproperty uchar red\n";
  o += "element face " + std::to_string(s.n_faces()) + "\n";
  o += "property list " + st.count + " " + st.index + " vertex_indices\n";
  if (st.extras) o += "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
  o += "end_header\n";
  const bool ascii = st.format == "ascii", big = st.format == "binary_big_endian";
  for (const auto& p : s.points) {
    if (ascii) {
      o += number(p[0]) + " " + number(p[1]) + " " + number(p[2]);
      if (st.extras) o += " 0.5 200";
      o += "\n";
    } else {
      for (int k = 0; k < 3; ++k) put(o, st.coordinate, p[k], big);
      if (st.extras) {
        put(o, "float", 0.5, big);
        put(o, "uchar", 200, big);
      }
    }
  }
  for (std::size_t f = 0; f < s.n_faces(); ++f) {
    if (ascii) {
      o += std::to_string(s.degree(f));
      for (int k = 0; k < s.degree(f); ++k) o += " " + std::to_string(s.face(f)[k]);
      o += "\n";
    } else {
      put(o, st.count, s.degree(f), big);
      for (int k = 0; k < s.degree(f); ++k) put(o, st.index, s.face(f)[k], big);
    }
  }
  if (st.extras) {
    if (ascii) {
      o += "0 1\n";
    } else {
      put(o, "int", 0, big);
      put(o, "int", 1, big);
    }
  }
  return o;
}

/// STL facets: the fan triangles of every face.
std::vector<std::array<diskify::Vec3, 3>> facets(const Soup& s) {
  std::vector<std::array<diskify::Vec3, 3>> out;
  for (std::size_t f = 0; f < s.n_faces(); ++f)
    for (int k = 1; k + 1 < s.degree(f); ++k)
      out.push_back({s.points[s.face(f)[0]], s.points[s.face(f)[k]], s.points[s.face(f)[k + 1]]});
  return out;
}

std::string stl_ascii(const Soup& s) {
  std::string o = "solid fixture\n";
  for (const auto& t : facets(s)) {
    o += "  facet normal 0 0 1\n    outer loop\n";
    for (const auto& p : t)
      o += "      vertex " + number(p[0]) + " " + number(p[1]) + " " + number(p[2]) + "\n";
    o += "    endloop\n  endfacet\n";
  }
  return o + "endsolid fixture\n";
}

std::string stl_binary(const Soup& s) {
  std::string o(80, ' ');
  o.replace(0, 16, "binary fixture  ");
  const auto t = facets(s);
  put(o, "uint", static_cast<double>(t.size()), false);
  for (const auto& tri : t) {
    for (int k = 0; k < 3; ++k) put(o, "float", k == 2 ? 1.0 : 0.0, false);
    for (const auto& p : tri)
      for (int k = 0; k < 3; ++k) put(o, "float", p[k], false);
    o += std::string(2, '\0');  // attribute byte count
  }
  return o;
}

/// A fixture whose polygons are merged back into quads where two consecutive triangles share
/// their diagonal (a, b, c), (a, c, d): exercises the readers' polygon paths.
Soup with_quads(const Soup& s) {
  Soup q;
  q.points = s.points;
  for (std::size_t f = 0; f < s.n_faces(); ++f) {
    const int* a = s.face(f);
    if (f + 1 < s.n_faces() && s.degree(f) == 3 && s.degree(f + 1) == 3) {
      const int* b = s.face(f + 1);
      if (a[0] == b[0] && a[2] == b[1]) {
        q.add_face({a[0], a[1], a[2], b[2]});
        ++f;
        continue;
      }
    }
    q.add_face(std::vector<int>(a, a + s.degree(f)));
  }
  return q;
}

void write(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) {
    std::fprintf(stderr, "make_seeds: cannot write %s\n", path.string().c_str());
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUTDIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  const std::vector<std::pair<std::string, Soup>> fixtures = {
      {"tetrahedron", fixtures::tetrahedron()},
      {"icosphere1", fixtures::icosphere(1)},
      {"torus", fixtures::torus(8, 4)},
      {"cylinder", fixtures::open_cylinder(8, 3)},
      {"disk", fixtures::disk(4)},
      {"moebius", fixtures::moebius(12, 2)},
      {"voxel_torus", fixtures::voxel_torus()},
      {"pair_of_pants", fixtures::pair_of_pants()},
      {"bowtie", fixtures::bowtie()},
      {"fin", fixtures::fin()},
      {"degenerate", fixtures::degenerate()},
      {"several_components", fixtures::several_components()},
  };
  const std::vector<PlyStyle> ply_styles = {
      {"ascii", "float", "uchar", "int", false},
      {"ascii", "double", "int", "uint", true},
      {"binary_little_endian", "float", "uchar", "int", false},
      {"binary_little_endian", "double", "ushort", "uint", true},
      {"binary_big_endian", "float", "uint8", "int32", false},
      {"binary_big_endian", "double", "uchar", "uint", true},
  };
  std::size_t files = 0, selector = 0;
  for (const auto& [name, soup] : fixtures) {
    const Soup quads = with_quads(soup);
    std::vector<std::pair<std::string, std::string>> obj_files = {
        {name + ".obj", obj(soup, false, false, false)},
        {name + ".quads-uv.obj", obj(quads, true, true, false)},
        {name + ".relative.obj", obj(soup, false, false, true)}};
    std::vector<std::pair<std::string, std::string>> off_files = {
        {name + ".off", off(soup, false, false)},
        {name + ".quads-comments-colors.off", off(quads, true, true)}};
    std::vector<std::pair<std::string, std::string>> ply_files;
    for (std::size_t k = 0; k < ply_styles.size(); ++k)
      ply_files.push_back({name + "." + ply_styles[k].format + "-" + std::to_string(k) + ".ply",
                           ply(k % 2 ? quads : soup, ply_styles[k])});
    std::vector<std::pair<std::string, std::string>> stl_files = {
        {name + ".ascii.stl", stl_ascii(soup)}, {name + ".binary.stl", stl_binary(soup)}};
    const std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>*>>
        formats = {
            {"obj", &obj_files}, {"off", &off_files}, {"ply", &ply_files}, {"stl", &stl_files}};
    for (std::size_t fmt = 0; fmt < formats.size(); ++fmt) {
      for (const auto& [file, bytes] : *formats[fmt].second) {
        write(out / formats[fmt].first / file, bytes);
        ++files;
        if (soup.n_faces() > diskify_fuzz::max_pipeline_faces ||
            soup.n_vertices() > diskify_fuzz::max_pipeline_vertices)
          continue;
        // Selector: this format, and pipeline, method and boundary cycling over the seeds.
        const int s = int(selector++);
        const unsigned char sel = static_cast<unsigned char>(
            fmt | (s & 1) << 2 | ((s / 2) % 5) << 3 | ((s / 10) % 4) << 6);
        const unsigned char pack = static_cast<unsigned char>(
            (s % 3) | ((s / 3) % 4) << 2 | ((s / 12) % 4) << 4 | ((s / 48) % 4) << 6);
        write(out / "pipeline" / (file + ".sel" + std::to_string(sel) + "-" + std::to_string(pack)),
              std::string(1, static_cast<char>(sel)) + std::string(1, static_cast<char>(pack)) +
                  bytes);
        ++files;
      }
    }
  }
  std::printf("make_seeds: %zu files in %s\n", files, out.string().c_str());
  return 0;
}
