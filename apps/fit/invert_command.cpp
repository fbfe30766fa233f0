// Placeholder until the 'invert' command lands (its owner replaces this file).
#include <cstdio>

#include "commands.h"

namespace dms::fit {

int RunInvert(std::span<const std::string>) {
    std::fprintf(stderr, "dms_fit invert: error: not implemented yet\n");
    return 1;
}

}  // namespace dms::fit
