#include "pitlab/core/text.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>

#include "pitlab/core/error.hpp"

namespace pitlab {

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string lower_extension(const std::filesystem::path& path) { return to_lower(path.extension().string()); }

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path.string()}, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::optional<double> parse_double(std::string_view s, bool* out_of_range) {
  if (out_of_range) *out_of_range = false;
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || p != s.data() + s.size()) return std::nullopt;
  if (ec == std::errc()) return v;
  if (ec != std::errc::result_out_of_range) return std::nullopt;
  // from_chars leaves v alone when out of range: strtod tells overflow (HUGE_VAL) from underflow.
  const double r = std::strtod(std::string(s).c_str(), nullptr);
  if (std::isinf(r)) {
    if (out_of_range) *out_of_range = true;
    return std::nullopt;
  }
  return r;
}

std::string utc_now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::optional<double> finite_number(const std::string& token) {
  char* end = nullptr;
  const double x = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::vector<double> finite_numbers(const std::string& text, const Location& where) {
  std::istringstream s(text);
  std::vector<double> v;
  for (std::string tok; s >> tok;) {
    const std::optional<double> x = finite_number(tok);
    if (!x) throw InputError(where, "'" + tok + "' is not a finite number");
    v.push_back(*x);
  }
  return v;
}

}  // namespace pitlab
