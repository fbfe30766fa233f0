#include <dms/version.h>

#include <CGAL/version.h>
#include <oneapi/tbb/version.h>

#define DMS_STRINGIFY_(x) #x
#define DMS_STRINGIFY(x) DMS_STRINGIFY_(x)

namespace dms {

const char *VersionString() { return DMS_VERSION_STRING; }

const char *BuildDependencies() {
    return "CGAL " DMS_STRINGIFY(CGAL_VERSION) ", oneTBB " TBB_VERSION_STRING;
}

}  // namespace dms
