// Running a built program from a test or a benchmark: its exit code and its output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace dms_test {

struct RunResult {
    int exitCode = -1;  ///< the program's exit status; -1 if it could not be run or was killed
    std::string out;    ///< what it wrote on stdout (and stderr, if merged)
};

/// Runs `exe` with `args` (shell-quoted by the caller) through the shell. stderr goes into
/// RunResult::out when mergeStderr, else to /dev/null.
inline RunResult RunProgram(const std::string &exe, const std::string &args, bool mergeStderr = true) {
    const std::string cmd = "\"" + exe + "\" " + args + (mergeStderr ? " 2>&1" : " 2>/dev/null");
    RunResult r;
    FILE *p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace dms_test
