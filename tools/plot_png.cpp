// The PNG drawing of diskify-plot: the SVG's layout (PlotFrame) rasterized at `scale` pixels
// per SVG unit, with a built-in 5x7 pixel font.
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>

#include "diskify/error.hpp"
#include "plot_svg.hpp"

namespace tools {

namespace {

struct Rgb {
  unsigned char r = 0, g = 0, b = 0;
};

Rgb parse_color(const std::string& hex) {
  auto digit = [](char c) { return c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10; };
  auto byte = [&](std::size_t i) {
    return (unsigned char)(digit(hex[i]) * 16 + digit(hex[i + 1]));
  };
  return {byte(1), byte(3), byte(5)};
}

// 5x7 glyphs, one 5-bit row each (bit 4 = leftmost column), drawn for this tool.
struct Glyph {
  char c;
  std::uint8_t rows[7];
  int drop = 0;  ///< rows below the baseline (descenders)
};
const Glyph kFont[] = {
    {' ', {0, 0, 0, 0, 0, 0, 0}},
    {'0', {0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110}},
    {'1', {0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'2', {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'3', {0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110}},
    {'4', {0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010}},
    {'5', {0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110}},
    {'6', {0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110}},
    {'7', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000}},
    {'8', {0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110}},
    {'9', {0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100}},
    {'A', {0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'B', {0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110}},
    {'C', {0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'D', {0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100}},
    {'E', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111}},
    {'F', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'G', {0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111}},
    {'H', {0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'I', {0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'J', {0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'K', {0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001}},
    {'L', {0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111}},
    {'M', {0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001}},
    {'N', {0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001}},
    {'O', {0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'P', {0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'Q', {0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101}},
    {'R', {0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001}},
    {'S', {0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110}},
    {'T', {0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100}},
    {'U', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'V', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'W', {0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010}},
    {'X', {0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001}},
    {'Y', {0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100}},
    {'Z', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111}},
    {'a', {0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111}},
    {'b', {0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110}},
    {'c', {0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'d', {0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111}},
    {'e', {0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110}},
    {'f', {0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000}},
    {'g', {0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110}, 2},
    {'h', {0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001}},
    {'i', {0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'j', {0b00010, 0b00000, 0b00110, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'k', {0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010}},
    {'l', {0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'m', {0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001}},
    {'n', {0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001}},
    {'o', {0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'p', {0b11110, 0b10001, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000}, 2},
    {'q', {0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001}, 2},
    {'r', {0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000}},
    {'s', {0b00000, 0b00000, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110}},
    {'t', {0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110}},
    {'u', {0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101}},
    {'v', {0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'w', {0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010}},
    {'x', {0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001}},
    {'y', {0b10001, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110}, 2},
    {'z', {0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'.', {0, 0, 0, 0, 0, 0b01100, 0b01100}},
    {',', {0, 0, 0, 0, 0b01100, 0b00100, 0b01000}},
    {':', {0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0}},
    {';', {0, 0b01100, 0b01100, 0, 0b01100, 0b00100, 0b01000}},
    {'(', {0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010}},
    {')', {0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000}},
    {'[', {0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110}},
    {']', {0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110}},
    {'-', {0, 0, 0, 0b11111, 0, 0, 0}},
    {'+', {0, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0}},
    {'=', {0, 0, 0b11111, 0, 0b11111, 0, 0}},
    {'/', {0, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0}},
    {'_', {0, 0, 0, 0, 0, 0, 0b11111}},
    {'%', {0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011}},
    {'<', {0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010}},
    {'>', {0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000}},
    {'\'', {0b01100, 0b00100, 0b01000, 0, 0, 0, 0}},
    {'"', {0b01010, 0b01010, 0b01010, 0, 0, 0, 0}},
    {'#', {0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010}},
    {'!', {0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0, 0b00100}},
    {'?', {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0, 0b00100}},
    {'*', {0, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0}},
    {'&', {0b01100, 0b10010, 0b10100, 0b01000, 0b10101, 0b10010, 0b01101}},
    {'\x01', {0b00000, 0b00000, 0b10001, 0b10001, 0b10011, 0b11101, 0b10000}},  // µ
};

const Glyph& glyph(char c) {
  for (const Glyph& g : kFont)
    if (g.c == c) return g;
  static const Glyph box{'?', {0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111}, 0};
  return box;
}

/// UTF-8 to the font's characters: µ (U+00B5) to '\x01', other non-ASCII to '?'.
std::string to_font(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = (unsigned char)s[i];
    if (c < 0x80) {
      out += char(c);
    } else if (c == 0xC2 && i + 1 < s.size() && (unsigned char)s[i + 1] == 0xB5) {
      out += '\x01';
      ++i;
    } else if ((c & 0xC0) != 0x80) {  // the first byte of another character
      out += '?';
    }
  }
  return out;
}

class Canvas {
 public:
  Canvas(int w, int h, double scale) : w_(w), h_(h), s_(scale), rgb_(std::size_t(w) * h * 3, 255) {}

  /// Pixels outside [x0, x1] x [y0, y1] (SVG units) are left alone until unclip().
  void clip(double x0, double y0, double x1, double y1) {
    cx0_ = x0 * s_;
    cy0_ = y0 * s_;
    cx1_ = x1 * s_;
    cy1_ = y1 * s_;
  }
  void unclip() { cx0_ = cy0_ = -1e30, cx1_ = cy1_ = 1e30; }

  /// A segment `width` SVG units wide; dashed: `dash` on, `dash` off (SVG units).
  void line(double x1, double y1, double x2, double y2, Rgb c, double width, double dash = 0) {
    x1 *= s_, y1 *= s_, x2 *= s_, y2 *= s_;
    const double r = std::max(0.5, 0.5 * width * s_), dx = x2 - x1, dy = y2 - y1;
    const double len2 = dx * dx + dy * dy;
    for (int y = int(std::floor(std::min(y1, y2) - r)); y <= int(std::ceil(std::max(y1, y2) + r));
         ++y)
      for (int x = int(std::floor(std::min(x1, x2) - r)); x <= int(std::ceil(std::max(x1, x2) + r));
           ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double t =
            len2 > 0 ? std::clamp(((px - x1) * dx + (py - y1) * dy) / len2, 0.0, 1.0) : 0.0;
        const double ex = x1 + t * dx - px, ey = y1 + t * dy - py;
        if (ex * ex + ey * ey > r * r) continue;
        if (dash > 0 && std::fmod(t * std::sqrt(len2), 2 * dash * s_) > dash * s_) continue;
        set(x, y, c);
      }
  }

  /// A filled polygon (SVG units) with a thin dark outline.
  void polygon(const std::vector<std::pair<double, double>>& p, Rgb fill) {
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (const auto& [x, y] : p) {
      x0 = std::min(x0, x * s_), x1 = std::max(x1, x * s_);
      y0 = std::min(y0, y * s_), y1 = std::max(y1, y * s_);
    }
    for (int y = int(std::floor(y0)); y <= int(std::ceil(y1)); ++y)
      for (int x = int(std::floor(x0)); x <= int(std::ceil(x1)); ++x) {
        const double px = (x + 0.5) / s_, py = (y + 0.5) / s_;
        bool in = false;
        for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
          if ((p[i].second > py) != (p[j].second > py) &&
              px < (p[j].first - p[i].first) * (py - p[i].second) / (p[j].second - p[i].second) +
                       p[i].first)
            in = !in;
        if (in) set(x, y, fill);
      }
    for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
      line(p[j].first, p[j].second, p[i].first, p[i].second, {34, 34, 34}, 0.5);
  }

  /// Text with its baseline at y (SVG units); `size` is the font size in SVG units; anchor 0
  /// start, 1 middle, 2 end; `vertical` reads bottom to top, anchored on (x, y) the same way.
  void text(double x, double y, const std::string& utf8, double size, Rgb c, int anchor = 0,
            bool vertical = false) {
    const std::string s = to_font(utf8);
    const double cell = size / 12.0 * 6.0 * s_;  // advance per character, device pixels
    const double dot = cell / 6.0;
    const double width = cell * double(s.size());
    double pen = -anchor * width / 2.0;
    for (char ch : s) {
      const Glyph& g = glyph(ch);
      for (int r = 0; r < 7; ++r)
        for (int col = 0; col < 5; ++col) {
          if (!((g.rows[r] >> (4 - col)) & 1)) continue;
          // Glyph cell (col, r): along the text, and up from the baseline.
          const double along = pen + col * dot, up = (7 - r - g.drop) * dot;
          for (int dy = 0; dy < int(std::ceil(dot)); ++dy)
            for (int dx = 0; dx < int(std::ceil(dot)); ++dx) {
              if (!vertical)
                set(int(x * s_ + along) + dx, int(y * s_ - up) + dy, c);
              else
                set(int(x * s_ - up) + dx, int(y * s_ - along) - dy, c);
            }
        }
      pen += cell;
    }
  }

  /// Width of `utf8` at `size`, SVG units.
  static double text_width(const std::string& utf8, double size) {
    return size / 12.0 * 6.0 * double(to_font(utf8).size());
  }

  Raster take() { return {w_, h_, std::move(rgb_)}; }

 private:
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    if (x < cx0_ || x >= cx1_ || y < cy0_ || y >= cy1_) return;
    unsigned char* p = &rgb_[(std::size_t(y) * std::size_t(w_) + std::size_t(x)) * 3];
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
  int w_, h_;
  double s_;
  std::vector<unsigned char> rgb_;
  double cx0_ = -1e30, cy0_ = -1e30, cx1_ = 1e30, cy1_ = 1e30;
};

constexpr double kPi = 3.14159265358979323846;

void marker(Canvas& cv, int shape, double x, double y, Rgb fill) {
  const double r = 3.5;
  std::vector<std::pair<double, double>> p;
  switch (shape % 6) {
    case 0:
      for (int i = 0; i < 16; ++i)
        p.emplace_back(x + r * std::cos(i * kPi / 8), y + r * std::sin(i * kPi / 8));
      break;
    case 1:
      p = {{x - r, y - r}, {x + r, y - r}, {x + r, y + r}, {x - r, y + r}};
      break;
    case 2:
      p = {{x, y - 1.2 * r}, {x + 1.1 * r, y + 0.8 * r}, {x - 1.1 * r, y + 0.8 * r}};
      break;
    case 3:
      p = {{x, y - 1.3 * r}, {x + 1.3 * r, y}, {x, y + 1.3 * r}, {x - 1.3 * r, y}};
      break;
    case 4:
      p = {{x, y + 1.2 * r}, {x + 1.1 * r, y - 0.8 * r}, {x - 1.1 * r, y - 0.8 * r}};
      break;
    default: {
      const double a = 0.4 * r;
      p = {{x - r, y - a}, {x - a, y - a}, {x - a, y - r}, {x + a, y - r},
           {x + a, y - a}, {x + r, y - a}, {x + r, y + a}, {x + a, y + a},
           {x + a, y + r}, {x - a, y + r}, {x - a, y + a}, {x - r, y + a}};
    }
  }
  cv.polygon(p, fill);
}

/// "10" and a raised, smaller exponent, anchored like Canvas::text.
void power_label(Canvas& cv, double x, double y, int k, int anchor) {
  const std::string e = std::to_string(k);
  const double w = Canvas::text_width("10", 12) + Canvas::text_width(e, 9);
  const double x0 = x - anchor * w / 2;
  cv.text(x0, y, "10", 12, {0, 0, 0});
  cv.text(x0 + Canvas::text_width("10", 12) + 0.5, y - 6, e, 9, {0, 0, 0});
}

}  // namespace

Raster rasterize_plot(const PlotData& data, const SvgOptions& options, int scale) {
  if (scale < 1 || scale > 8)
    throw diskify::Error(diskify::ErrorCode::invalid_option, "scale 1..8");
  const PlotFrame f = make_frame(data, options);
  Canvas cv(int(f.width) * scale, int(f.height) * scale, scale);
  const Rgb black{0, 0, 0}, faint{238, 238, 238}, major{204, 204, 204}, frame{51, 51, 51};
  if (!options.title.empty()) cv.text(f.width / 2, 28, options.title, 15, black, 1);
  for (std::size_t i = 0; i + 1 < f.x_decades.size(); ++i)
    for (int m = 2; m <= 9; ++m) {
      const double x = f.px(m * std::pow(10.0, f.x_decades[i]));
      cv.line(x, f.top, x, f.bottom, faint, 1);
    }
  for (std::size_t i = 0; i + 1 < f.y_decades.size(); ++i)
    for (int m = 2; m <= 9; ++m) {
      const double y = f.py(m * std::pow(10.0, f.y_decades[i]));
      cv.line(f.left, y, f.right, y, faint, 1);
    }
  for (int k : f.x_decades) {
    const double x = f.px(std::pow(10.0, k));
    cv.line(x, f.top, x, f.bottom + 5, major, 1);
    power_label(cv, x, f.bottom + 20, k, 1);
  }
  for (int k : f.y_decades) {
    const double y = f.py(std::pow(10.0, k));
    cv.line(f.left - 5, y, f.right, y, major, 1);
    power_label(cv, f.left - 8, y + 4, k, 2);
  }
  cv.line(f.left, f.top, f.right, f.top, frame, 1);
  cv.line(f.left, f.bottom, f.right, f.bottom, frame, 1);
  cv.line(f.left, f.top, f.left, f.bottom, frame, 1);
  cv.line(f.right, f.top, f.right, f.bottom, frame, 1);
  cv.text((f.left + f.right) / 2, f.height - 12, "triangles", 12, black, 1);
  cv.text(22, (f.top + f.bottom) / 2, "seconds", 12, black, 1, true);

  const double xlo = std::pow(10.0, f.x_decades.front()), xhi = std::pow(10.0, f.x_decades.back());
  cv.clip(f.left, f.top, f.right, f.bottom);
  cv.line(f.px(xlo), f.py(f.reference * xlo), f.px(xhi), f.py(f.reference * xhi), {85, 85, 85}, 1.2,
          5);
  cv.unclip();

  const bool shapes = data.groups.size() <= 12;
  auto shape_of = [&](const std::string& g) {
    if (!shapes) return 0;
    return int(std::find(data.groups.begin(), data.groups.end(), g) - data.groups.begin());
  };
  for (std::size_t si = 0; si < data.series.size(); ++si) {
    const Rgb color = parse_color(series_color(data, si));
    std::map<std::string, std::vector<PlotPoint>> by_group;
    for (const auto& p : data.series[si].points) by_group[p.group].push_back(p);
    for (auto& [group, points] : by_group) {
      std::sort(points.begin(), points.end(),
                [](const PlotPoint& a, const PlotPoint& b) { return a.triangles < b.triangles; });
      for (std::size_t i = 1; i < points.size(); ++i)
        cv.line(f.px(points[i - 1].triangles), f.py(points[i - 1].seconds),
                f.px(points[i].triangles), f.py(points[i].seconds), color, 1.5);
    }
    for (const auto& p : data.series[si].points)
      marker(cv, shape_of(p.group), f.px(p.triangles), f.py(p.seconds), color);
  }

  double ly = f.top + 6;
  const double lx = f.right + 18;
  for (std::size_t si = 0; si < data.series.size(); ++si) {
    const Rgb color = parse_color(series_color(data, si));
    cv.line(lx, ly, lx + 22, ly, color, 2);
    marker(cv, 0, lx + 11, ly, color);
    cv.text(lx + 30, ly + 4, data.series[si].stage.label, 12, black);
    ly += 18;
  }
  if (shapes && data.groups.size() > 1) {
    ly += 8;
    for (std::size_t g = 0; g < data.groups.size(); ++g) {
      marker(cv, int(g), lx + 11, ly, {255, 255, 255});
      cv.text(lx + 30, ly + 4, data.groups[g], 12, black);
      ly += 18;
    }
  } else if (!shapes) {
    ly += 8;
    cv.text(lx, ly + 4, std::to_string(data.groups.size()) + " meshes, one point each per stage",
            12, black);
    ly += 18;
  }
  ly += 8;
  char ref_label[96];
  std::snprintf(ref_label, sizeof ref_label, "O(n): %.3g \xC2\xB5s per triangle",
                f.reference * 1e6);
  cv.line(lx, ly, lx + 22, ly, {85, 85, 85}, 1.2, 5);
  cv.text(lx + 30, ly + 4, ref_label, 12, black);
  cv.text(lx + 30, ly + 18, "(median of " + data.series.back().stage.name + ")", 10, black);
  return cv.take();
}

std::vector<unsigned char> encode_png(const Raster& image) {
  std::vector<unsigned char> out;
  auto sink = [](void* context, void* data, int size) {
    auto* v = static_cast<std::vector<unsigned char>*>(context);
    const auto* bytes = static_cast<const unsigned char*>(data);
    v->insert(v->end(), bytes, bytes + size);
  };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3))
    throw diskify::Error(diskify::ErrorCode::internal, "PNG encoding failed");
  return out;
}

}  // namespace tools
