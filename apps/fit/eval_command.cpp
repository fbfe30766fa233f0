// Placeholder until the 'eval' command lands (its owner replaces this file).
#include <cstdio>

#include "commands.h"

namespace dms::fit {

int RunEval(std::span<const std::string>) {
    std::fprintf(stderr, "dms_fit eval: error: not implemented yet\n");
    return 1;
}

}  // namespace dms::fit
