// dms/util/timer.h: the wall-clock stage timer behind every Stats::seconds field of libdms and
// the host's timings (util: research API, not needed by a host).
#pragma once

#include <chrono>

namespace dms {

/// Seconds of wall-clock time (steady clock) since construction or the last Reset().
class Timer {
  public:
    using Clock = std::chrono::steady_clock;

    Timer() : start(Clock::now()) {}
    /// Seconds since the start.
    double Seconds() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
    /// Restarts the timer.
    void Reset() { start = Clock::now(); }
    /// Seconds since the start, and restarts the timer (consecutive stages).
    double Lap() {
        const Clock::time_point now = Clock::now();
        const double s = std::chrono::duration<double>(now - start).count();
        start = now;
        return s;
    }

  private:
    Clock::time_point start;
};

}  // namespace dms
