// Line-oriented reader for the delimited text files pitlab reads (GCP lists, polygons, XYZ/CSV
// clouds): skips blank lines and '#' comments, keeps line numbers for error messages, and hands out
// fields as string_views into its line buffer (valid until the next call to next()).
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "pitlab/core/error.hpp"

namespace pitlab {

class CsvReader {
 public:
  // delimiter ',' splits on commas (fields trimmed of spaces); ' ' splits on runs of spaces/tabs;
  // 0 picks ',' when the first data line contains a comma, else whitespace.
  explicit CsvReader(const std::filesystem::path& path, char delimiter = ',');
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  // Advances to the next data line; false at end of file.
  bool next();
  const std::vector<std::string_view>& fields() const { return fields_; }
  std::size_t line() const { return line_; }
  const std::string& file() const { return file_; }
  // Comment lines seen so far, without the leading '#' and surrounding spaces.
  const std::vector<std::string>& comments() const { return comments_; }

  Location where(std::size_t field_index, std::string detail = {}) const;
  // The field as a finite or non-finite double; throws InputError naming line, column and `name`.
  double number(std::size_t field_index, std::string_view name) const;

 private:
  std::string file_;
  std::FILE* f_ = nullptr;
  char* buf_ = nullptr;
  std::size_t cap_ = 0;
  char delimiter_;
  std::size_t line_ = 0;
  std::string_view text_;
  std::vector<std::string_view> fields_;
  std::vector<std::string> comments_;
};

// Value of a "key: value" comment among `comments` ("frame: UTM35N" -> "UTM35N"); empty if absent.
std::string comment_value(const std::vector<std::string>& comments, std::string_view key);

// The current line read as a header: each column's index by name. Throws InputError naming the
// file, line and column for a name given twice or a `required` name missing (files whose columns
// are read by name, in any order: a repeated name would hide the header's width).
std::map<std::string, std::size_t, std::less<>> header_columns(const CsvReader& csv, std::initializer_list<std::string_view> required);

}  // namespace pitlab
