#include "output.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

#include "pyfmt.hpp"
#include "schema.hpp"

namespace dem2d {

namespace fs = std::filesystem;

void CsvFile::open(const std::string& path, const std::vector<std::string>& columns) {
  close();
  ncol_ = columns.size();
  path_ = path;
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw IoError(path + ": " + std::strerror(errno));
  std::string h;
  for (size_t k = 0; k < columns.size(); ++k) h += (k ? "," : "") + columns[k];
  h += "\n";
  put(h);
}

void CsvFile::put(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), f_) != text.size()) {
    const int e = errno;
    std::fclose(f_);
    f_ = nullptr;
    throw IoError(path_ + ": " + std::strerror(e));
  }
}

void CsvFile::flush() {
  if (f_ && std::fflush(f_) != 0) {
    const int e = errno;
    std::fclose(f_);
    f_ = nullptr;
    throw IoError(path_ + ": " + std::strerror(e));
  }
}

CsvFile::~CsvFile() {
  if (f_) std::fclose(f_);
}

void CsvFile::close() {
  if (!f_) return;
  const bool bad = std::fflush(f_) != 0 || std::ferror(f_);
  const int e = errno;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (bad || !closed) throw IoError(path_ + ": " + std::strerror(bad ? e : errno));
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
  put(line);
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

namespace {

// Writes text to path (checked); throws IoError.
void write_text(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw IoError(path + ": " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                  std::fflush(f) == 0;
  const int e = errno;
  if (std::fclose(f) != 0 || !ok) throw IoError(path + ": " + std::strerror(ok ? errno : e));
}

// run.json through run.json.tmp and a rename: a reader never sees half a file.
void write_meta(const std::string& dir, const Json& meta) {
  const std::string tmp = dir + "/run.json.tmp";
  try {
    write_text(tmp, json_text(meta) + "\n");
  } catch (const IoError&) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), (dir + "/run.json").c_str()) != 0)
    throw IoError(dir + "/run.json: " + std::strerror(errno));
}

// The short run.json written over the placeholder's reserved bytes (no new space needed).
void write_meta_in_place(const std::string& dir, Json head) {
  std::string text = json_text(head) + "\n";
  if (text.size() > kRunJsonReserve) {
    Json small = Json::object();
    small["format"] = 1;
    small["status"] = head["status"];
    small["message"] = head["message"].get<std::string>().substr(0, kRunJsonReserve / 2);
    text = json_text(small) + "\n";
  }
  std::FILE* f = std::fopen((dir + "/run.json").c_str(), "r+");
  if (!f) return;
  std::fwrite(text.data(), 1, text.size(), f);
  std::fflush(f);
  if (::ftruncate(fileno(f), static_cast<off_t>(text.size())) != 0) {}
  std::fclose(f);
}

Json with_status(Json meta, const std::string& status, const std::string& message) {
  meta["status"] = status;
  meta["message"] = message;
  return meta;
}

}  // namespace

RunWriter::RunWriter(const std::string& out, const std::vector<std::string>& extra,
                     const Json& head)
    : claim_(out), final_(claim_.final_dir()), partial_(claim_.partial_dir()), head_(head) {
  Json ph = with_status(head_, "failed", "the run did not finish: it was killed, or is "
                                         "still running (" + final_ + ".lock is then held)");
  std::string text = json_text(ph) + "\n";
  if (text.size() < kRunJsonReserve) text += std::string(kRunJsonReserve - text.size(), ' ');
  try {
    write_text(partial_ + "/run.json", text);
    const Schema& s = schema();
    auto cols = s.history_columns;
    cols.insert(cols.end(), extra.begin(), extra.end());
    history_.open(partial_ + "/history.csv", cols);
    breakage_.open(partial_ + "/breakage.csv", s.breakage_columns);
    history_.flush();
    breakage_.flush();
  } catch (const IoError&) {  // not even the headers fit: nothing is left
    remove_tree(partial_);
    throw;
  }
}

void RunWriter::finish(const Json& meta) {
  history_.close();
  breakage_.close();
  write_meta(partial_, meta);
  fs::rename(partial_, final_);
  claim_.release();
}

void RunWriter::fail(Json meta, const std::string& status, const std::string& message) {
  try {
    history_.close();
  } catch (const IoError&) {}
  try {
    breakage_.close();
  } catch (const IoError&) {}
  try {
    write_meta(partial_, with_status(std::move(meta), status, message));
  } catch (const std::exception&) {
    write_meta_in_place(partial_, with_status(head_, status, message));
  }
  claim_.release();
}

}  // namespace dem2d
