#pragma once
// The HTML gallery of a diskify-batch run: one static page (inline CSS, no JavaScript, relative
// links to the pictures) with a card per mesh.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "markup.hpp"

namespace tools {

/// One mesh of the gallery.
struct GalleryEntry {
  std::string name;       ///< the batch's output name (file stem, made unique)
  std::string input;      ///< the input path
  std::string status;     ///< ok, failed, timeout, crashed; "not run" without a batch record
  std::string detail;     ///< the error text of a failure
  double seconds = -1.0;  ///< the worker's wall time, < 0 if unknown
  nlohmann::json report;  ///< the mesh's JSON report (null if none)
  /// Picture file names relative to the page, "" for a picture that does not exist.
  std::string layout, regions, checker;
};

/// A relative link: every byte outside A-Z a-z 0-9 - . _ ~ / percent-encoded.
std::string url_escape(const std::string& path);

/// The page: a summary line (meshes, ok, failed), the failures listed with their error text,
/// then one card per entry sorted by name: name, input, status (the error text for a failure),
/// faces, charts, the metrics the report holds (area and angle discrepancy, flipped, overlap,
/// packing utilization), seconds, and the three pictures (UV layout, regions, checker), each a
/// link to itself. Every name and message is HTML-escaped.
std::string gallery_html(std::vector<GalleryEntry> entries, const std::string& title);

/// The entries of `names` in the output folder `outdir`: the last batch.jsonl record of each
/// name, its report (<name>.json), and the pictures <name>.layout.png, <name>.regions.png and
/// <name>.checker.png that exist (for meshes that did not fail).
std::vector<GalleryEntry> gallery_entries(const std::string& outdir,
                                          const std::vector<std::string>& names);

/// Writes outdir/index.html (atomically) for `names`; returns its path.
std::string write_gallery(const std::string& outdir, const std::vector<std::string>& names);

}  // namespace tools
