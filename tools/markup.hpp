#pragma once
/// \file markup.hpp
/// Escaping text for the HTML and SVG the tools write.

#include <string>

namespace tools {

/// Text with & < > " ' replaced by their entities (valid in HTML and in XML / SVG).
inline std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  return out;
}

}  // namespace tools
