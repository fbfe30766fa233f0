// Internal: the constants of a dipole profile's channels, for libdms's own code and its white-box
// tests (the dms_internal target). Not installed; header-only, so it needs no exported symbol.
#pragma once

#include <dms/diffusion/profile.h>

namespace dms::detail {

struct ProfileAccess {
    /// Double constants of channel c (0..2) of a dipole profile; all zero for fitted profiles.
    static const DipoleChannelD &DipoleChannel(const DiffusionProfile &p, int c) {
        return p.dipoleD[c];
    }
};

}  // namespace dms::detail
