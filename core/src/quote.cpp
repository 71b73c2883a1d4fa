#include "pitlab/core/quote.hpp"

#include <fmt/format.h>

#include "pitlab/core/error.hpp"

namespace pitlab {
namespace {

bool is_control(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

}  // namespace

std::string shell_quote(std::string_view s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\0') throw Error("a shell word cannot hold a NUL byte");
    out += c == '\'' ? std::string_view("'\\''") : std::string_view(&c, 1);
  }
  return out + "'";
}

std::string gnuplot_string(std::string_view s) {
  // gnuplot 5.4 reads '' inside a single-quoted string as a quote only when no quote is next to
  // the pair ('a''''b' prints a' and ends there), so each ' is joined on as "'" instead.
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'.\"'\".'";
    else
      out += is_control(c) ? ' ' : c;
  }
  return out + "'";
}

std::string gnuplot_data_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? '\'' : is_control(c) ? ' ' : c;
  return out + "\"";
}

std::string povray_string(std::string_view s) {
  std::string shown(s);
  for (char& k : shown) k = is_control(k) ? '?' : k;
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (is_control(c)) throw Error(fmt::format("'{}' holds a control character (shown as ?), which a POV-Ray string cannot take", shown));
    // POV-Ray keeps a backslash as itself unless a quote follows, so one before a quote or at the
    // end would swallow the quote that closes the string.
    if (c == '\\' && (i + 1 == s.size() || s[i + 1] == '"'))
      throw Error(fmt::format("'{}' has a backslash before a quote or at its end, which a POV-Ray string cannot take", shown));
    if (c == '"') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace pitlab
