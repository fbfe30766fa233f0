// Internal: live progress within a parallel stage. Workers call Add(n) as items finish; the
// callback runs from one thread at a time (a worker that finds another one reporting skips its
// report), so it stays cheap and the ProgressCallback contract holds.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

#include <dms/multiple_scattering.h>

namespace dms::detail {

class ProgressTicker {
  public:
    ProgressTicker(const ProgressCallback &callback, const char *stage, int64_t total)
        : callback_(callback), stage_(stage), total_(total) {}
    /// n more items done (thread-safe).
    void Add(int64_t n) {
        if (!callback_) return;
        int64_t now = done_ += n;
        std::unique_lock lock(mutex_, std::try_to_lock);
        if (lock.owns_lock()) callback_(stage_, now, total_);
    }
    /// The final tick (total of total); call once the parallel work has finished.
    void Finish() {
        if (!callback_) return;
        std::lock_guard lock(mutex_);
        callback_(stage_, total_, total_);
    }

  private:
    const ProgressCallback &callback_;
    const char *stage_;
    int64_t total_;
    std::atomic<int64_t> done_{0};
    std::mutex mutex_;
};

}  // namespace dms::detail
