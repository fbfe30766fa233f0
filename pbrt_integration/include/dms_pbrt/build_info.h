// dms_pbrt/build_info.h: versions of the libraries the host was built with.
#pragma once

#include <string>

namespace dms::pbrt {

/// One line per library: libdms, Embree, OpenEXR, CGAL, oneTBB.
std::string BuildInfo();

}  // namespace dms::pbrt
