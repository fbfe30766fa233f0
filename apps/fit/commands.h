// Subcommands of dms_fit. Each takes the arguments after the subcommand name, prints its
// results to stdout and its errors (one line, "dms_fit <cmd>: error: ...") to stderr, and returns
// the process exit code (0 success, 1 bad input or failed fit).
#pragma once

#include <span>
#include <string>

namespace dms::fit {

int RunEval(std::span<const std::string> args);    ///< dms_fit eval   (eval_command.cpp)
int RunFit(std::span<const std::string> args);     ///< dms_fit fit    (fit_command.cpp)
int RunInvert(std::span<const std::string> args);  ///< dms_fit invert (invert_command.cpp)

}  // namespace dms::fit
