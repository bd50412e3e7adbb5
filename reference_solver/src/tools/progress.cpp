#include "progress.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace dem2d {

namespace {
constexpr double kRedraw = 0.25;  // s between redraws on a terminal

// PROGRESS_DELAY (s before a terminal line appears, default 2) and PROGRESS_PLAIN_EVERY
// (s between plain lines, default 30), as comparison's runner reads them.
double env_seconds(const char* name, double fallback) {
  const char* v = std::getenv(name);
  char* end = nullptr;
  const double x = v ? std::strtod(v, &end) : fallback;
  return v && end != v && x >= 0 ? x : fallback;
}

bool env_off(const char* name) {
  const char* v = std::getenv(name);
  return v && (std::strcmp(v, "0") == 0 || std::strcmp(v, "off") == 0);
}
}  // namespace

Progress::Progress(long steps, double duration) : steps_(steps), duration_(duration) {
  t0_ = last_ = Clock::now();
  delay_ = env_seconds("PROGRESS_DELAY", 2.0);
  plain_every_ = env_seconds("PROGRESS_PLAIN_EVERY", 30.0);
  if (env_off("RUN_PROGRESS")) return;
  tty_ = ::isatty(STDERR_FILENO) == 1;
  const char* ci = std::getenv("CI");
  plain_ = !tty_ && !(ci && *ci);
}

void Progress::tick(long step, double t, long breakages) {
  // Every step: a clock read (~25 ns) is nothing beside a step, and a large scene's few
  // long steps (29 929 grains: 4 s each) would otherwise never show a line.
  if (!tty_ && !plain_) return;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const double total = std::chrono::duration<double>(now - t0_).count();
  // On a terminal the first line comes once PROGRESS_DELAY has passed, then every kRedraw
  // (a run shorter than kRedraw under PROGRESS_DELAY=0 showed none).
  if (tty_ ? (total < delay_ || (drawn_ && since < kRedraw)) : since < plain_every_) return;
  last_ = now;
  draw(step, t, breakages, false);
}

void Progress::finish(long step, double t, long breakages) {
  if (drawn_) draw(step, t, breakages, true);
}

void Progress::draw(long step, double t, long breakages, bool last) {
  const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
  const double rate = wall > 0 ? step / wall : 0.0;
  const double eta = rate > 0 ? (steps_ - step) / rate : 0.0;
  char line[160];
  std::snprintf(line, sizeof line,
                "dem2d run: %3.0f%% t = %.4g/%.4g s, %.3g steps/s, %ld breakages, %s %.0f s",
                100.0 * step / (steps_ > 0 ? steps_ : 1), t, duration_, rate, breakages,
                last ? "took" : "ETA", last ? wall : eta);
  if (tty_)
    std::fprintf(stderr, "\r%s\033[K%s", line, last ? "\n" : "");
  else
    std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace dem2d
