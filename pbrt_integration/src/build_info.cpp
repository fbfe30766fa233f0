#include <dms_pbrt/build_info.h>

#include <dms/version.h>

namespace dms::pbrt {

std::string BuildInfo() {
    std::string s = "libdms ";
    s += VersionString();
    s += "\nEmbree " DMS_EMBREE_VERSION "\nOpenEXR " DMS_OPENEXR_VERSION "\n";
    s += BuildDependencies();
    s += "\n";
    return s;
}

}  // namespace dms::pbrt
