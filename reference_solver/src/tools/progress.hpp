// Progress of `dem2d run` on stderr. On a terminal, once the run has lasted 2 s, one line
// redrawn in place (like tqdm): percent of the simulated time, t, steps/s, breakages so
// far, ETA, and a last line at the end. Not on a terminal: a plain line every 30 s,
// none when $CI is set (PROGRESS_DELAY, PROGRESS_PLAIN_EVERY change the 2 s and 30 s). RUN_PROGRESS=0 turns both off (comparison's runner, which
// draws its own bar from the history file, sets it).
#pragma once
#include <chrono>

namespace dem2d {

class Progress {
 public:
  Progress(long steps, double duration);
  void tick(long step, double t, long breakages);  // cheap: looks at the clock every 64 steps
  void finish(long step, double t, long breakages);

 private:
  void draw(long step, double t, long breakages, bool last);
  using Clock = std::chrono::steady_clock;
  long steps_;
  double duration_;
  bool tty_ = false, plain_ = false, drawn_ = false;
  double delay_ = 2.0, plain_every_ = 30.0;
  Clock::time_point t0_, last_;
};

}  // namespace dem2d
