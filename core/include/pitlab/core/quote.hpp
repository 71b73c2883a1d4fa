// Strings written into another program's language: a shell script, a gnuplot script or data file,
// a POV-Ray scene. Every string that comes from a user's file (a sweep's axis values, a study's
// paths and names) goes through one of these before it reaches such a file, so that it stays
// data and never becomes a command (docs/architecture.md, "What a config file can make pitlab do").
// Commands themselves are run without a shell (core/process.hpp).
#pragma once

#include <string>
#include <string_view>

namespace pitlab {

// A POSIX sh word that expands to exactly `s`: single quotes, each ' written as '\'' (POSIX.1-2017,
// XCU 2.2.2: nothing is special inside single quotes). A NUL byte is an Error (no shell word holds one).
std::string shell_quote(std::string_view s);

// A gnuplot string expression showing `s`: single-quoted literals (no backslash escapes, no macro
// `@` or backquote command substitution inside them, unlike double quotes) joined by gnuplot's
// string concatenation `.` to "'" where `s` holds a quote ("it's" -> 'it'."'".'s'; gnuplot's own
// '' escape fails next to another quote). Line breaks and other control characters become
// spaces, because a newline would end the string and start a new gnuplot command. Valid wherever
// gnuplot takes a string expression: titles, labels, xtics lists.
std::string gnuplot_string(std::string_view s);

// A double-quoted column of a gnuplot data file (a bar label read with xtic()): " becomes ',
// control characters become spaces, so the label stays one column of one row.
std::string gnuplot_data_string(std::string_view s);

// A POV-Ray 3.7 string literal (with its double quotes) for a file name: " is written \" and every
// other byte as itself (POV-Ray 3.7.0.10 reads \" in an #include name as a quote and keeps any
// other backslash; a \\ stays two backslashes). An Error naming the string where it cannot be
// written so: a control character, or a backslash before a quote or at the end.
std::string povray_string(std::string_view s);

}  // namespace pitlab
