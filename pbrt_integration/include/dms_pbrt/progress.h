// dms_pbrt/progress.h: pbrt-style progress bars on stderr for long stages.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include <dms/multiple_scattering.h>

namespace dms::pbrt {

/// Draws one bar per stage ("irradiance [+++++     ] (1.2s|2.4s)"), redrawn at most 10 times a
/// second, finished with a newline when the stage completes or another one starts. Silent
/// when disabled (--quiet, or stderr is not a terminal).
class ProgressReporter {
  public:
    explicit ProgressReporter(bool enabled) : enabled_(enabled) {}
    ~ProgressReporter() { Finish(); }
    /// True if stderr is a terminal.
    static bool StderrIsTerminal();

    void Update(const char *stage, int64_t done, int64_t total);
    void Finish();
    /// A ProgressCallback forwarding to this reporter (which must outlive it).
    ProgressCallback Callback() {
        return [this](const char *s, int64_t d, int64_t t) { Update(s, d, t); };
    }

  private:
    void Draw(int64_t done, int64_t total, bool final);

    bool enabled_;
    std::mutex mutex_;
    std::string stage_;
    int64_t lastDone_ = 0, lastTotal_ = 0;
    std::chrono::steady_clock::time_point start_, lastDraw_;
};

}  // namespace dms::pbrt
