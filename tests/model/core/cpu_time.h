#pragma once
// CPU time, for the performance budgets of tests. Wall-clock time on a shared machine includes whatever
// else the cores run (another build, two busy loops), so a budget on it fails by load alone; the CPU time
// the measured code itself consumed does not grow while it waits for a core, so a budget on it holds under
// load and still catches a slower algorithm.
#include <sys/resource.h>
#include <time.h>

namespace n3dmm::testing {

// Seconds of CPU this thread has used (user + system). For work done on the calling thread.
inline double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// Seconds of CPU used by this process's finished and waited-for children (user + system), every thread
// of them: for a budget on a whole command run through popen/pclose.
inline double childrenCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

}  // namespace n3dmm::testing
