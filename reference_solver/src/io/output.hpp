// Run output format v1: DIR.partial/ with history.csv, breakage.csv, snapshots/ and
// run.json, renamed to DIR/ when the run ends (out_dir.hpp: which folders may be
// replaced, the lock). Every write is checked: a failed write or close throws IoError,
// and the run then ends as DIR.partial with run.json status "failed". Floats are
// written in Python's repr() spelling (pyfmt.hpp), as the YADE side writes them.
#pragma once
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "json.hpp"
#include "out_dir.hpp"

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

// A write, flush or close that failed (disk full, quota, file size limit).
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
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
  void flush();  // throws IoError
  void close();  // throws IoError when the buffered data could not be written

 private:
  void put(const std::string& text);
  std::FILE* f_ = nullptr;
  std::size_t ncol_ = 0;
  std::string path_;
};

std::string snapshot_name(double t);  // "%.6f"

class RunWriter {
 public:
  // Claims DIR (throws OutRefused), creates DIR.partial/ with snapshots/ and a
  // placeholder run.json (`head` plus status "failed": what a killed run leaves).
  RunWriter(const std::string& out, const std::vector<std::string>& extra_columns,
            const Json& head);
  CsvFile& history() { return history_; }
  CsvFile& breakage() { return breakage_; }
  const std::string& partial() const { return partial_; }
  // Closes the files, writes run.json into DIR.partial and renames it to DIR (throws
  // IoError when a file could not be written: nothing is renamed then).
  void finish(const Json& meta);
  // Leaves DIR.partial with run.json saying `status` ("failed", "interrupted"); never
  // throws (on a full disk a short run.json is written over the placeholder).
  void fail(Json meta, const std::string& status, const std::string& message);

 private:
  OutClaim claim_;
  std::string final_, partial_;
  CsvFile history_, breakage_;
  Json head_;
};

void remove_tree(const std::string& path);

}  // namespace dem2d
