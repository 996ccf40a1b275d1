#pragma once
// Whitespace/comma separated text tables as used by the TUM RGB-D tools:
// lines whose first non-blank character is '#' and blank lines are skipped;
// tokens are separated by any mix of spaces, tabs and commas (TUM's
// associate.py replaces ',' and '\t' by ' ' before splitting).
#include <string>
#include <vector>

namespace popslam {

struct TextRow {
  int line = 0;  // 1-based line number in the file
  std::vector<std::string> tokens;
};

/// Reads every data row of a text table; throws InputError(path, 0) when the
/// file cannot be opened.
std::vector<TextRow> read_text_table(const std::string& path);

/// Parses a finite double; throws InputError(file, line) naming the token.
double parse_number(const std::string& token, const std::string& file, int line);

/// Throws InputError(file, row.line) unless the row has at least n tokens.
void require_columns(const TextRow& row, std::size_t n, const std::string& file);

}  // namespace popslam
