// dms_render: renders a pbrt-v4-format scene with translucent materials.
#include <cstdio>
#include <cstring>
#include <string>

#include <dms/version.h>
#include <dms_pbrt/build_info.h>

int main(int argc, char **argv) {
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--version") == 0) {
            std::printf("dms_render %s\n%sCeres %s\n", DMS_VERSION_STRING,
                        dms::pbrt::BuildInfo().c_str(), DMS_CERES_VERSION);
            return 0;
        }
    }
    std::fprintf(stderr, "dms_render: rendering is not implemented yet; try --version\n");
    return 1;
}
