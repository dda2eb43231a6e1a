// The clock of the engine's reports: CPU seconds of the calling thread. The core is single-threaded, so this is
// its wall time on an idle machine, and other jobs on a shared machine do not inflate it.
#pragma once

#include <ctime>

namespace segrefine {

inline double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace segrefine
