#include "popslam/io/text_table.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "popslam/core/error.h"

namespace popslam {

std::vector<TextRow> read_text_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::vector<TextRow> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
    TextRow row;
    row.line = n;
    std::string tok;
    bool comment = false;
    for (char c : line) {
      if (c == ' ' || c == '\t' || c == ',') {
        if (!tok.empty()) row.tokens.push_back(std::move(tok)), tok.clear();
      } else {
        if (row.tokens.empty() && tok.empty() && c == '#') {
          comment = true;
          break;
        }
        tok.push_back(c);
      }
    }
    if (comment) continue;
    if (!tok.empty()) row.tokens.push_back(std::move(tok));
    if (!row.tokens.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

double parse_number(const std::string& token, const std::string& file, int line) {
  const char* s = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    throw InputError(file, line, "expected a number, got '" + token + "'");
  return v;
}

void require_columns(const TextRow& row, std::size_t n, const std::string& file) {
  if (row.tokens.size() < n)
    throw InputError(file, row.line,
                     "expected " + std::to_string(n) + " columns, got " + std::to_string(row.tokens.size()));
}

}  // namespace popslam
