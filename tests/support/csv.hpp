#pragma once
// CSV files as analysis::write_csv writes them: comment lines, the "# units:" line, the header
// and the rows, read back for the tests of the figure tables.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace spinshear::test_support {

struct Csv {
  std::vector<std::string> comments;  ///< the "# ..." lines, without "# "
  std::vector<std::string> header;    ///< column names
  std::vector<std::string> units;     ///< from the "# units:" line, one per column
  std::vector<std::vector<std::string>> rows;

  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::out_of_range("no column " + name);
  }
  std::string cell(std::size_t row, const std::string& name) const {
    return rows.at(row).at(column(name));
  }
  double number(std::size_t row, const std::string& name) const {
    const std::string text = cell(row, name);
    if (text.empty()) return std::nan("");
    std::size_t used = 0;
    const double x = std::stod(text, &used);
    if (used != text.size()) throw std::runtime_error("not a number: " + text);
    return x;
  }
};

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}

inline Csv read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  Csv csv;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# ", 0) == 0) {
      csv.comments.push_back(line.substr(2));
      if (line.rfind("# units: ", 0) == 0) csv.units = split_csv_line(line.substr(9));
    } else if (csv.header.empty()) {
      csv.header = split_csv_line(line);
    } else {
      csv.rows.push_back(split_csv_line(line));
    }
  }
  return csv;
}

}  // namespace spinshear::test_support
