// Run output format v1: DIR.partial/ with history.csv, breakage.csv, snapshots/ and
// run.json, renamed to DIR/ when the run ends (an older DIR is replaced). Floats are
// written as Python's repr() writes them, so runs compare byte for byte.
#pragma once
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "json.hpp"

namespace dem2d {

// One CSV cell: a number, an integer or empty ("not applicable").
struct Cell {
  enum class Kind { Empty, Float, Int, Text } kind = Kind::Empty;
  double f = 0;
  long long i = 0;
  std::string s;
  Cell() = default;
  Cell(double v) : kind(Kind::Float), f(v) {}
  Cell(int v) : kind(Kind::Int), i(v) {}
  Cell(long v) : kind(Kind::Int), i(v) {}
  Cell(long long v) : kind(Kind::Int), i(v) {}
  Cell(std::string v) : kind(Kind::Text), s(std::move(v)) {}
  static Cell opt(bool valid, double v) { return valid ? Cell(v) : Cell(); }
};

class CsvFile {
 public:
  CsvFile() = default;
  CsvFile(const std::string& path, const std::vector<std::string>& columns) { open(path, columns); }
  ~CsvFile();
  void open(const std::string& path, const std::vector<std::string>& columns);
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  void row(const std::vector<Cell>& cells);
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::size_t ncol_ = 0;
  std::string path_;
};

std::string snapshot_name(double t);  // "%.6f"

class RunWriter {
 public:
  // Creates DIR.partial/ (removing a stale one) with snapshots/.
  RunWriter(const std::string& out, const std::vector<std::string>& extra_columns);
  CsvFile& history() { return history_; }
  CsvFile& breakage() { return breakage_; }
  const std::string& partial() const { return partial_; }
  // Writes run.json into DIR.partial and renames it to DIR.
  void finish(const Json& meta);
  // Leaves DIR.partial with a run.json saying "failed".
  void fail(Json meta, const std::string& message);

 private:
  std::string final_, partial_;
  CsvFile history_, breakage_;
};

void remove_tree(const std::string& path);

}  // namespace dem2d
