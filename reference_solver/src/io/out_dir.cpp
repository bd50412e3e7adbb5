#include "out_dir.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <set>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dem2d {

namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& t) {
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

// Entries of a snapshots/ or vtk/ folder: regular files of the kinds a run writes.
bool only_files_ending(const fs::path& d, std::initializer_list<const char*> suffixes) {
  std::error_code ec;
  for (auto it = fs::directory_iterator(d, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) return false;
    const std::string n = it->path().filename().string();
    bool ok = false;
    for (const char* s : suffixes) ok = ok || ends_with(n, s);
    if (!ok) return false;
  }
  return !ec;
}

std::string why(const std::string& path, int err) {
  return path + ": --out: " + std::strerror(err);
}

}  // namespace

bool is_run_folder(const std::string& dir) {
  static const std::set<std::string> files = {"run.json", "run.json.tmp", "history.csv",
                                              "breakage.csv", "task.json", "task.json.tmp"};
  std::error_code ec;
  if (fs::is_symlink(dir, ec) || !fs::is_directory(dir, ec)) return false;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (it->is_symlink(ec)) return false;
    if (n == "snapshots" && it->is_directory(ec)) {
      if (!only_files_ending(it->path(), {".grains.csv", ".contacts.csv"})) return false;
    } else if (n == "vtk" && it->is_directory(ec)) {
      if (!only_files_ending(it->path(), {".vtp", ".pvd"})) return false;
    } else if (!files.count(n) || !it->is_regular_file(ec)) {
      return false;
    }
  }
  return !ec;
}

OutClaim::OutClaim(const std::string& out) {
  std::string o = out;
  while (o.size() > 1 && o.back() == '/') o.pop_back();
  if (o.empty() || o == "/" || o == "." || o == ".." || ends_with(o, "/.") || ends_with(o, "/.."))
    throw OutRefused(out + ": --out: expected a folder name");
  final_ = o;
  partial_ = o + ".partial";
  lock_ = o + ".lock";
  for (const std::string& d : {final_, partial_}) {
    std::error_code ec;
    auto st = fs::symlink_status(d, ec);
    if (!fs::exists(st)) continue;
    if (!fs::is_directory(st))
      throw OutRefused(d + ": --out: exists and is not a folder; refusing to replace it");
    if (!is_run_folder(d))
      throw OutRefused(d + ": --out: exists and is not a run folder (it holds files no run "
                           "writes); refusing to replace it");
  }
  fs::path parent = fs::path(final_).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw OutRefused(parent.string() + ": --out: cannot create the folder (" +
                             ec.message() + ")");
  }
  // flock on DIR.lock; a lock file unlinked by its previous holder is retried.
  for (int attempt = 0;; ++attempt) {
    fd_ = ::open(lock_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutRefused(why(lock_, errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      int e = errno;
      ::close(fd_);
      fd_ = -1;
      if (e == EWOULDBLOCK)
        throw OutRefused(final_ + ": --out: another run is writing into it (" + lock_ +
                         " is held)");
      throw OutRefused(why(lock_, e));
    }
    struct stat a, b;
    if (::fstat(fd_, &a) == 0 && ::stat(lock_.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
        a.st_dev == b.st_dev)
      break;
    ::close(fd_);
    fd_ = -1;
    if (attempt > 100) throw OutRefused(lock_ + ": --out: the lock keeps changing");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::write(fd_, pid.data(), pid.size()) < 0) {
    int e = errno;
    release();
    throw OutRefused(why(lock_, e));
  }
  std::error_code ec;
  fs::remove_all(partial_, ec);
  if (!ec) fs::remove_all(final_, ec);  // a re-run never leaves a stale DIR beside DIR.partial
  if (!ec) fs::create_directories(fs::path(partial_) / "snapshots", ec);
  if (ec) {
    release();
    throw OutRefused(partial_ + ": --out: " + ec.message());
  }
}

void OutClaim::release() {
  if (fd_ < 0) return;
  ::unlink(lock_.c_str());
  ::close(fd_);
  fd_ = -1;
}

OutClaim::~OutClaim() { release(); }

}  // namespace dem2d
