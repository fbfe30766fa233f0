// Placeholder until the 'fit' command lands (its owner replaces this file).
#include <cstdio>

#include "commands.h"

namespace dms::fit {

int RunFit(std::span<const std::string>) {
    std::fprintf(stderr, "dms_fit fit: error: not implemented yet\n");
    return 1;
}

}  // namespace dms::fit
