// Small text helpers shared by the readers and the CLI.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pitlab {

struct Location;  // error.hpp

// ASCII lower case (file extensions, keywords); other bytes unchanged.
std::string to_lower(std::string_view s);
// A path's extension in lower case, with its dot (".ply"), empty when it has none.
std::string lower_extension(const std::filesystem::path& path);
// Text safe inside XML and HTML elements and attribute values (& < > " escaped).
std::string xml_escape(std::string_view text);
// The whole content of a file, bytes as they are; InputError naming the file if it cannot be read.
std::string read_file(const std::filesystem::path& path);
// The whole of `s` as a decimal number (std::from_chars' syntax: no spaces, no leading '+'; "nan"
// and "inf" are numbers, callers reject them where a coordinate must be finite), or nullopt. A
// value beyond a double's range ("1e999") is nullopt with *out_of_range set, never 0 or infinity;
// one too small to represent ("1e-999") is the nearest double, 0 or subnormal, as strtod rounds it.
std::optional<double> parse_double(std::string_view s, bool* out_of_range = nullptr);
// `s` without its leading and trailing whitespace (std::isspace).
std::string_view trim(std::string_view s);
// The whole of `token` as a finite number in strtod's syntax (a leading '+' or spaces allowed,
// hexadecimal floats too: the exchange formats' writers are not all C++), or nullopt.
std::optional<double> finite_number(const std::string& token);
// The whitespace-separated tokens of `text` as finite numbers (finite_number's syntax);
// InputError at `where` naming the first token that is not one (COLMAP's text lines, Metashape's
// XML values).
std::vector<double> finite_numbers(const std::string& text, const Location& where);
// The current time in UTC as ISO 8601 with seconds ("2026-12-15T20:31:15Z"), for records.
std::string utc_now_iso8601();

}  // namespace pitlab
