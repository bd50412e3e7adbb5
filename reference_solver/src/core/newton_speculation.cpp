#include "newton_speculation.hpp"

#include <pthread.h>
#include <sched.h>

#include <exception>

namespace dem2d {

ColdTryAhead::ColdTryAhead() : worker_([this] { work(); }) {}

ColdTryAhead::~ColdTryAhead() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
    cancel_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

bool ColdTryAhead::start(const std::vector<Contact>& c, const Body* b, std::size_t nb,
                         const BodyMetric& metric, const NewtonOptions& o) {
  std::lock_guard<std::mutex> lock(m_);
  if (job_ || busy_) return false;
  c_ = c;
  b_.assign(b, b + nb);
  metric_ = metric;
  const std::size_t m = c.size();
  qn_.assign(o.qn, o.qn + m);
  qt_.assign(o.qt, o.qt + m);
  wn_.assign(o.wn, o.wn + m);
  wt_.assign(o.wt, o.wt + m);
  o_ = o;
  o_.qn = qn_.data();
  o_.qt = qt_.data();
  o_.wn = wn_.data();
  o_.wt = wt_.data();
  first_ = cold_try_first(o);
  cancel_ = false;
  job_ = pending_ = true;
  ++started_;
  cv_.notify_all();
  return true;
}

NewtonTry ColdTryAhead::take(int first) {
  std::unique_lock<std::mutex> lock(m_);
  if (!pending_) return {};
  pending_ = false;
  cv_.wait(lock, [this] { return !job_ && !busy_; });
  if (result_.cancelled || first != first_) return {};
  ++used_;
  return std::move(result_);
}

void ColdTryAhead::cancel() {
  std::lock_guard<std::mutex> lock(m_);
  if (!pending_) return;
  pending_ = false;
  cancel_ = true;
}

void ColdTryAhead::work() {
  // Idle priority: the try runs on a core nothing else wants (another run's core is not
  // taken from it); when the stepper waits for it, the stepper's own core is free.
  sched_param idle{};
  pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);
  std::unique_lock<std::mutex> lock(m_);
  for (;;) {
    cv_.wait(lock, [this] { return job_ || stop_; });
    if (stop_) return;
    job_ = false;
    busy_ = true;
    lock.unlock();
    NewtonTry t;
    t.cancelled = true;  // also if it throws (out of memory): the step then runs it in turn
    if (!cancel_.load()) {
      try {
        // What newton_iterate's cold try does, on the copy (newton_solve's TableProblem).
        const TableProblem p(c_, b_.data(), b_.size(), metric_, o_);
        t = newton_try(p.s, std::vector<double>(2 * c_.size(), 0.0), o_, first_,
                       o_.max_iterations, false, p.residual, p.sweeps, &cancel_);
      } catch (const std::exception&) {  // t stays cancelled
      }
    }
    lock.lock();
    result_ = std::move(t);
    busy_ = false;
    cv_.notify_all();
  }
}

}  // namespace dem2d
