#include "gallery.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "diskify/io.hpp"

namespace tools {
namespace {

namespace fs = std::filesystem;

/// The number at `path` (a JSON pointer) in `j`, or NaN if it is missing or not a number.
double number_at(const nlohmann::json& j, const char* path) {
  if (!j.is_object()) return std::nan("");
  const nlohmann::json::json_pointer pointer(path);
  if (!j.contains(pointer)) return std::nan("");
  const nlohmann::json& v = j.at(pointer);
  if (v.is_number()) return v.get<double>();
  if (v.is_string() && v.get<std::string>() == "inf") return HUGE_VAL;
  return std::nan("");
}

std::string format(const char* pattern, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, pattern, x);
  return buf;
}

/// A table row if the value is known.
void row(std::string& out, const char* label, double x, const char* pattern, double factor = 1) {
  if (std::isnan(x)) return;
  out += "<tr><th>";
  out += label;
  out += "</th><td>";
  out += std::isinf(x) ? std::string("inf") : format(pattern, x * factor);
  out += "</td></tr>\n";
}

void picture(std::string& out, const std::string& file, const char* caption,
             const std::string& name) {
  out += "<figure>";
  if (file.empty()) {
    out += "<div class=\"none\">no picture</div>";
  } else {
    const std::string href = url_escape(file);
    out += "<a href=\"" + href + "\"><img src=\"" + href + "\" alt=\"" + caption + " of " +
           html_escape(name) + "\" loading=\"lazy\"></a>";
  }
  out += "<figcaption>";
  out += caption;
  out += "</figcaption></figure>";
}

const char* style =
    "body{font-family:system-ui,sans-serif;margin:1.5em;background:#fafafa;color:#222}"
    "h1{font-size:1.4em}.summary{margin-bottom:1em}"
    ".failures li{color:#a00}"
    ".cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(36em,1fr));gap:1em}"
    ".card{background:#fff;border:1px solid #ccc;border-radius:6px;padding:0.8em}"
    ".card.bad{border-color:#c00;background:#fff6f6}"
    ".card h2{font-size:1.1em;margin:0 0 0.3em 0;word-break:break-all}"
    ".input{color:#666;font-size:0.85em;word-break:break-all}"
    ".status{font-weight:bold}.status.ok{color:#070}.status.bad{color:#c00}"
    ".error{font-family:monospace;white-space:pre-wrap;color:#a00;margin:0.4em 0}"
    "table{border-collapse:collapse;font-size:0.9em;margin:0.4em 0}"
    "th{text-align:left;font-weight:normal;color:#555;padding-right:1em}"
    "td{font-variant-numeric:tabular-nums}"
    ".pictures{display:flex;gap:0.5em}figure{margin:0;flex:1;min-width:0;text-align:center}"
    "figure img{width:100%;height:auto;border:1px solid #ddd;image-rendering:auto}"
    "figcaption{font-size:0.8em;color:#555}"
    ".none{aspect-ratio:1;border:1px dashed #ccc;color:#999;display:flex;align-items:center;"
    "justify-content:center;font-size:0.8em}";

}  // namespace

std::string url_escape(const std::string& path) {
  static const char* digits = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += digits[c >> 4];
      out += digits[c & 15];
    }
  }
  return out;
}

std::string gallery_html(std::vector<GalleryEntry> entries, const std::string& title) {
  std::sort(entries.begin(), entries.end(),
            [](const GalleryEntry& a, const GalleryEntry& b) { return a.name < b.name; });
  std::size_t ok = 0;
  for (const auto& e : entries) ok += e.status == "ok" ? 1 : 0;
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  out += html_escape(title);
  out += "</title>\n<style>";
  out += style;
  out += "</style>\n</head>\n<body>\n<h1>" + html_escape(title) + "</h1>\n";
  out += "<p class=\"summary\">" + std::to_string(entries.size()) +
         " meshes: " + std::to_string(ok) + " ok, " + std::to_string(entries.size() - ok) +
         " failed.</p>\n";
  if (ok < entries.size()) {
    out += "<ul class=\"failures\">\n";
    for (const auto& e : entries)
      if (e.status != "ok")
        out += "<li><a href=\"#" + url_escape(e.name) + "\">" + html_escape(e.name) +
               "</a>: " + html_escape(e.status) +
               (e.detail.empty() ? "" : " &mdash; " + html_escape(e.detail)) + "</li>\n";
    out += "</ul>\n";
  }
  out += "<div class=\"cards\">\n";
  for (const auto& e : entries) {
    const bool good = e.status == "ok";
    out += "<section class=\"card" + std::string(good ? "" : " bad") + "\" id=\"" +
           html_escape(url_escape(e.name)) + "\">\n<h2>" + html_escape(e.name) + "</h2>\n";
    if (!e.input.empty()) out += "<div class=\"input\">" + html_escape(e.input) + "</div>\n";
    out += "<div class=\"status " + std::string(good ? "ok" : "bad") + "\">" +
           html_escape(e.status) + "</div>\n";
    if (!e.detail.empty()) out += "<div class=\"error\">" + html_escape(e.detail) + "</div>\n";
    const nlohmann::json& r = e.report;
    std::string table;
    double faces = number_at(r, "/mesh/faces");
    if (std::isnan(faces)) faces = number_at(r, "/repair/input_faces");
    row(table, "faces", faces, "%.0f");
    row(table, "charts", number_at(r, "/parameterization/charts"), "%.0f");
    row(table, "disks (cut)", number_at(r, "/cut/disks"), "%.0f");
    row(table, "area discrepancy", number_at(r, "/metrics/area_discrepancy"), "%.4g");
    row(table, "angle discrepancy", number_at(r, "/metrics/angle_discrepancy"), "%.4g");
    row(table, "flipped", number_at(r, "/metrics/flipped"), "%.2f%%", 100.0);
    row(table, "overlap", number_at(r, "/metrics/overlap"), "%.2f%%", 100.0);
    row(table, "utilization", number_at(r, "/packing/utilization"), "%.1f%%", 100.0);
    row(table, "seconds", e.seconds >= 0.0 ? e.seconds : std::nan(""), "%.2f");
    if (!table.empty()) out += "<table>\n" + table + "</table>\n";
    out += "<div class=\"pictures\">";
    picture(out, e.layout, "UV layout", e.name);
    picture(out, e.regions, "regions", e.name);
    picture(out, e.checker, "checker", e.name);
    out += "</div>\n</section>\n";
  }
  out += "</div>\n</body>\n</html>\n";
  return out;
}

std::vector<GalleryEntry> gallery_entries(const std::string& outdir,
                                          const std::vector<std::string>& names) {
  // The last record of each name wins (a resumed batch appends).
  std::map<std::string, nlohmann::json> records;
  {
    std::ifstream in((fs::path(outdir) / "batch.jsonl").string());
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (j.is_object() && j.contains("name") && j["name"].is_string())
        records[j["name"].get<std::string>()] = j;
    }
  }
  std::vector<GalleryEntry> entries;
  for (const auto& name : names) {
    GalleryEntry e;
    e.name = name;
    e.status = "not run";
    const auto it = records.find(name);
    if (it != records.end()) {
      const nlohmann::json& j = it->second;
      e.input = j.value("input", "");
      e.status = j.value("status", "unknown");
      e.detail = j.value("detail", "");
      e.seconds = j.value("seconds", -1.0);
    }
    const fs::path report = fs::path(outdir) / (name + ".json");
    if (std::ifstream in{report.string()}) {
      e.report = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (e.report.is_discarded()) e.report = nullptr;
    }
    if (e.status == "ok") {
      auto existing = [&](const char* suffix) {
        const std::string file = name + suffix;
        return fs::exists(fs::path(outdir) / file) ? file : std::string();
      };
      e.layout = existing(".layout.png");
      e.regions = existing(".regions.png");
      e.checker = existing(".checker.png");
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

std::string write_gallery(const std::string& outdir, const std::vector<std::string>& names) {
  const std::string path = (fs::path(outdir) / "index.html").string();
  const std::string html =
      gallery_html(gallery_entries(outdir, names), "Diskify gallery: " + outdir);
  diskify::write_file_atomically(path, [&](std::ostream& out) {
    out.write(html.data(), static_cast<std::streamsize>(html.size()));
  });
  return path;
}

}  // namespace tools
