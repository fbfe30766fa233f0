// dms_fit: evaluates diffusion profiles and fits compact profiles to them with Ceres.
#include <cstdio>
#include <cstring>

#include <dms/version.h>

int main(int argc, char **argv) {
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--version") == 0) {
            std::printf("dms_fit %s\nlibdms %s\nEmbree %s\nOpenEXR %s\n%s\nCeres %s\n",
                        DMS_VERSION_STRING, dms::VersionString(), DMS_EMBREE_VERSION,
                        DMS_OPENEXR_VERSION, dms::BuildDependencies(), DMS_CERES_VERSION);
            return 0;
        }
    }
    std::fprintf(stderr, "usage: dms_fit eval|fit|invert ... (see --help)\n");
    return 1;
}
