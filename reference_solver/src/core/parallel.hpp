// A fixed team of threads for the colour-parallel sweep: `run(f)` calls f(k) on members
// k = 0..size-1 (the caller is member 0) and returns when all have finished; `barrier()`
// inside f waits for every member. Members spin briefly on an atomic (a sweep over a
// colour takes microseconds), then sleep on a condition variable between runs.
#pragma once
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dem2d {

class ThreadTeam {
 public:
  explicit ThreadTeam(int n);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;
  int size() const { return n_; }
  void run(const std::function<void(int)>& f);
  void barrier();

 private:
  void work(int k);
  int n_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<long> generation_{0};
  std::atomic<int> done_{0};
  std::atomic<int> arrived_{0};
  std::atomic<long> phase_{0};
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::condition_variable cv_;
};

// CPUs this process may run on (its affinity mask: taskset, cgroup cpusets). Decides
// whether the optional helper thread runs (newton_speculation.hpp).
int thread_budget();

// f(b) for b = 0..n-1 in contiguous ranges, one per member (on this thread without a team).
template <class F>
void for_blocks(ThreadTeam* team, std::size_t n, F f) {
  const int T = team ? team->size() : 1;
  if (T == 1) {
    for (std::size_t b = 0; b < n; ++b) f(b);
    return;
  }
  team->run([&](int k) {
    for (std::size_t b = n * k / T; b < n * (k + 1) / T; ++b) f(b);
  });
}

}  // namespace dem2d
