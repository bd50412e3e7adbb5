#include "parallel.hpp"

#include <sched.h>

#include <chrono>

namespace dem2d {

namespace {
inline void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
constexpr int kSpins = 2000;  // about 5-10 us of spinning before yielding or sleeping
}  // namespace

ThreadTeam::ThreadTeam(int n) : n_(n < 1 ? 1 : n) {
  for (int k = 1; k < n_; ++k) threads_.emplace_back([this, k] { work(k); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard<std::mutex> g(m_);
    stop_ = true;
    generation_.fetch_add(1);
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void ThreadTeam::work(int k) {
  long seen = 0;
  for (;;) {
    int spins = 0;
    while (generation_.load(std::memory_order_acquire) == seen) {
      if (++spins < kSpins) {
        pause();
        continue;
      }
      std::unique_lock<std::mutex> l(m_);
      cv_.wait(l, [&] { return generation_.load() != seen; });
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_) return;
    (*job_)(k);
    done_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void ThreadTeam::run(const std::function<void(int)>& f) {
  if (n_ == 1) {
    f(0);
    return;
  }
  job_ = &f;
  done_.store(0);
  {
    std::lock_guard<std::mutex> g(m_);
    generation_.fetch_add(1, std::memory_order_acq_rel);
  }
  cv_.notify_all();
  f(0);
  for (int spins = 0; done_.load(std::memory_order_acquire) != n_ - 1; ++spins)
    if (spins < kSpins) pause(); else std::this_thread::yield();
}

void ThreadTeam::barrier() {
  if (n_ == 1) return;
  const long ph = phase_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == n_ - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    phase_.fetch_add(1, std::memory_order_acq_rel);
    return;
  }
  // spin, then yield: on a loaded machine the other member may be descheduled
  for (int spins = 0; phase_.load(std::memory_order_acquire) == ph; ++spins)
    if (spins < kSpins) pause(); else std::this_thread::yield();
}

int thread_budget() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(std::thread::hardware_concurrency());
}

}  // namespace dem2d
