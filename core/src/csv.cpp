#include "pitlab/core/csv.hpp"

#include <charconv>
#include <cstring>
#include <fmt/format.h>

#include "pitlab/core/text.hpp"

namespace pitlab {
namespace {
// Spaces and tabs around a field (and the line end), not the other whitespace core/text.hpp trim takes.
std::string_view trim_field(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}
}  // namespace

CsvReader::CsvReader(const std::filesystem::path& path, char delimiter) : file_(path.string()), delimiter_(delimiter) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError({file_}, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError({file_}, "is a directory, not a file");
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw InputError({file_}, fmt::format("cannot open: {}", std::strerror(errno)));
}

CsvReader::~CsvReader() {
  if (f_) std::fclose(f_);
  std::free(buf_);
}

bool CsvReader::next() {
  while (true) {
    const ssize_t len = ::getline(&buf_, &cap_, f_);
    if (len < 0) return false;
    ++line_;
    std::string_view s = trim_field(std::string_view(buf_, static_cast<std::size_t>(len)));
    if (line_ == 1 && s.starts_with("\xEF\xBB\xBF")) s.remove_prefix(3);  // UTF-8 byte order mark
    if (s.empty()) continue;
    if (s.front() == '#') {
      comments_.emplace_back(trim_field(s.substr(1)));
      continue;
    }
    if (delimiter_ == 0) delimiter_ = s.find(',') != std::string_view::npos ? ',' : ' ';
    text_ = s;
    fields_.clear();
    if (delimiter_ == ' ') {
      std::size_t i = 0;
      while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
        std::size_t j = i;
        while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
        if (j > i) fields_.push_back(s.substr(i, j - i));
        i = j;
      }
    } else {
      std::size_t start = 0;
      for (std::size_t i = 0; i <= s.size(); ++i)
        if (i == s.size() || s[i] == delimiter_) {
          fields_.push_back(trim_field(s.substr(start, i - start)));
          start = i + 1;
        }
    }
    return true;
  }
}

Location CsvReader::where(std::size_t k, std::string detail) const {
  std::size_t column = 0;
  if (k < fields_.size()) column = static_cast<std::size_t>(fields_[k].data() - text_.data()) + 1;
  return {file_, line_, column, std::move(detail)};
}

double CsvReader::number(std::size_t k, std::string_view name) const {
  if (k >= fields_.size())
    throw InputError(where(k, fmt::format("column '{}'", name)),
                     fmt::format("missing value (line has {} fields)", fields_.size()));
  const std::string_view s = fields_[k];
  bool too_large = false;
  const std::optional<double> v = parse_double(s, &too_large);
  if (!v)
    throw InputError(where(k, fmt::format("column '{}'", name)),
                     too_large ? fmt::format("'{}' is beyond the range of a double", s) : fmt::format("'{}' is not a number", s));
  return *v;
}

std::map<std::string, std::size_t, std::less<>> header_columns(const CsvReader& csv, std::initializer_list<std::string_view> required) {
  std::map<std::string, std::size_t, std::less<>> col;
  for (std::size_t i = 0; i < csv.fields().size(); ++i)
    if (!col.emplace(std::string(csv.fields()[i]), i).second)
      throw InputError(csv.where(i, "header"), fmt::format("column '{}' appears twice", csv.fields()[i]));
  for (const std::string_view need : required)
    if (!col.count(need)) throw InputError(csv.where(0, "header"), fmt::format("missing column '{}'", need));
  return col;
}

std::string comment_value(const std::vector<std::string>& comments, std::string_view key) {
  for (const auto& c : comments) {
    const auto colon = c.find(':');
    if (colon == std::string::npos) continue;
    if (trim_field(std::string_view(c).substr(0, colon)) == key) return std::string(trim_field(std::string_view(c).substr(colon + 1)));
  }
  return {};
}

}  // namespace pitlab
