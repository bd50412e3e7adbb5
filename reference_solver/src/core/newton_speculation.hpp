// The Newton stage's cold try, run ahead on a second thread while Gauss-Seidel sweeps.
// newton_iterate's cold try (newton_core.hpp) starts from r = 0 and reads only the step's
// problem (the table's geometry, the bodies' masses, q), which the sweeps do not change.
// So once a step's Gauss-Seidel has run engine.reference.cold_try_after sweeps without
// converging, the stepper copies the problem and a worker thread, at idle priority (it
// takes only a core nothing else wants), runs the cold try on the copy;
// if the sweeps and then the warm try fail, newton_solve takes its result instead of
// running it: the same iterates as in turn (bit-identical), the wait hidden behind the
// sweeps and the warm try. A step that converges cancels it: the worker stops before its
// next iteration, and a worker still busy with a cancelled try is not waited for (that
// step runs its cold try in turn).
#pragma once
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "newton.hpp"

namespace dem2d {

class ColdTryAhead {
 public:
  ColdTryAhead();
  ~ColdTryAhead();
  ColdTryAhead(const ColdTryAhead&) = delete;
  ColdTryAhead& operator=(const ColdTryAhead&) = delete;
  // Copies the step's problem and starts its cold try (from iteration cold_try_first(o)),
  // unless the worker is still busy; false then.
  bool start(const std::vector<Contact>& c, const Body* b, std::size_t nbodies,
             const BodyMetric& metric, const NewtonOptions& o);
  // The step's try, waited for: r empty if none was started since the last take/cancel,
  // or if it began at another iteration than `first`.
  NewtonTry take(int first);
  // The step does not need it.
  void cancel();
  long started() const { return started_; }
  long used() const { return used_; }

 private:
  void work();
  std::mutex m_;
  std::condition_variable cv_;
  bool job_ = false, busy_ = false, stop_ = false, pending_ = false;
  std::atomic<bool> cancel_{false};
  // The copy the try runs on (its residual and sweeps overwrite c_ and b_).
  std::vector<Contact> c_;
  std::vector<Body> b_;
  BodyMetric metric_;
  std::vector<double> qn_, qt_, wn_, wt_;
  NewtonOptions o_;
  int first_ = 0;
  NewtonTry result_;
  long started_ = 0, used_ = 0;
  std::thread worker_;
};

}  // namespace dem2d
