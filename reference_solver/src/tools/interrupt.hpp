// SIGINT, SIGTERM and SIGHUP during a run: the handler only records the signal; the step
// loop polls it, stops, and leaves DIR.partial with run.json status "interrupted"
// (exit 128 + signal number, as a shell reports a signal).
#pragma once

namespace dem2d {

void catch_interrupts();   // installs the handlers (idempotent)
int interrupt_signal();    // 0, or the first signal received since catch_interrupts()
const char* signal_name(int sig);

}  // namespace dem2d
