#include "output.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "pyfmt.hpp"
#include "schema.hpp"

namespace dem2d {

namespace fs = std::filesystem;

void CsvFile::open(const std::string& path, const std::vector<std::string>& columns) {
  close();
  ncol_ = columns.size();
  path_ = path;
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": " + std::strerror(errno));
  std::string h;
  for (size_t k = 0; k < columns.size(); ++k) h += (k ? "," : "") + columns[k];
  h += "\n";
  std::fputs(h.c_str(), f_);
}

CsvFile::~CsvFile() { close(); }

void CsvFile::close() {
  if (f_) std::fclose(f_);
  f_ = nullptr;
}

void CsvFile::row(const std::vector<Cell>& cells) {
  if (cells.size() != ncol_)
    throw std::logic_error(path_ + ": " + std::to_string(cells.size()) + " values for " +
                           std::to_string(ncol_) + " columns");
  std::string line;
  for (size_t k = 0; k < cells.size(); ++k) {
    if (k) line += ',';
    const Cell& c = cells[k];
    switch (c.kind) {
      case Cell::Kind::Empty: break;
      case Cell::Kind::Float: line += py_repr(c.f); break;
      case Cell::Kind::Int: line += std::to_string(c.i); break;
      case Cell::Kind::Text: line += c.s; break;
    }
  }
  line += '\n';
  std::fputs(line.c_str(), f_);
}

std::string snapshot_name(double t) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6f", t);
  return b;
}

void remove_tree(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
}

RunWriter::RunWriter(const std::string& out, const std::vector<std::string>& extra) {
  std::string o = out;
  while (o.size() > 1 && o.back() == '/') o.pop_back();
  final_ = o;
  partial_ = o + ".partial";
  remove_tree(partial_);
  fs::create_directories(fs::path(partial_) / "snapshots");
  const Schema& s = schema();
  auto cols = s.history_columns;
  cols.insert(cols.end(), extra.begin(), extra.end());
  history_.open(partial_ + "/history.csv", cols);
  breakage_.open(partial_ + "/breakage.csv", s.breakage_columns);
}

static void write_meta(const std::string& dir, const Json& meta) {
  std::string path = dir + "/run.json";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": " + std::strerror(errno));
  std::string text = to_json(meta) + "\n";
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

void RunWriter::finish(const Json& meta) {
  history_.close();
  breakage_.close();
  write_meta(partial_, meta);
  std::string old = final_ + ".old";
  if (fs::exists(final_)) {
    remove_tree(old);
    fs::rename(final_, old);
  }
  fs::rename(partial_, final_);
  remove_tree(old);
}

void RunWriter::fail(Json meta, const std::string& message) {
  history_.close();
  breakage_.close();
  meta["status"] = "failed";
  meta["message"] = message;
  write_meta(partial_, meta);
}

}  // namespace dem2d
