// Claiming the folder a run writes: `--out DIR` is refused (OutRefused, exit 2, nothing
// touched) when DIR or DIR.partial exists and is not a run folder, when DIR.lock is held
// by another run, or when the parent cannot be written. Once claimed, the previous DIR
// and DIR.partial are removed, DIR.partial/ is created with a placeholder run.json
// (status "failed": what a killed run leaves) that is padded so that a final status can
// always be written in place, even on a full disk.
#pragma once
#include <stdexcept>
#include <string>

namespace dem2d {

struct OutRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// True when every entry of dir is one a run writes (an empty folder qualifies).
bool is_run_folder(const std::string& dir);

class OutClaim {
 public:
  OutClaim() = default;
  explicit OutClaim(const std::string& out);  // throws OutRefused
  ~OutClaim();
  OutClaim(const OutClaim&) = delete;
  OutClaim& operator=(const OutClaim&) = delete;
  const std::string& final_dir() const { return final_; }
  const std::string& partial_dir() const { return partial_; }
  void release();  // removes DIR.lock (while still holding it) and closes it

 private:
  std::string final_, partial_, lock_;
  int fd_ = -1;
};

// Size of the placeholder run.json: room for the short status written in place.
constexpr std::size_t kRunJsonReserve = 4096;

}  // namespace dem2d
