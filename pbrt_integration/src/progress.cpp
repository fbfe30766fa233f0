#include <dms_pbrt/progress.h>

#include <unistd.h>

#include <cstdio>

namespace dms::pbrt {

bool ProgressReporter::StderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

void ProgressReporter::Update(const char *stage, int64_t done, int64_t total) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    auto now = std::chrono::steady_clock::now();
    if (stage_ != stage) {
        if (!stage_.empty()) Draw(lastTotal_, lastTotal_, true);
        stage_ = stage;
        start_ = now;
        lastDraw_ = now - std::chrono::seconds(1);
    }
    lastDone_ = done;
    lastTotal_ = total;
    bool complete = total > 0 && done >= total;
    if (complete) {
        Draw(done, total, true);
        stage_.clear();
    } else if (now - lastDraw_ > std::chrono::milliseconds(100)) {
        Draw(done, total, false);
        lastDraw_ = now;
    }
}

void ProgressReporter::Finish() {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stage_.empty()) Draw(lastDone_, lastTotal_, true);
    stage_.clear();
}

void ProgressReporter::Draw(int64_t done, int64_t total, bool final) {
    constexpr int kWidth = 40;
    double f = total > 0 ? double(done) / double(total) : 1.0;
    if (f > 1) f = 1;
    int plus = int(f * kWidth);
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double remaining = f > 0 ? elapsed / f - elapsed : 0;
    std::string bar(size_t(plus), '+');
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r%-16s [%s] (%.1fs|%.1fs)%s", stage_.c_str(), bar.c_str(), elapsed,
                 final ? 0.0 : remaining, final ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace dms::pbrt
