// Uses only the installed public headers of libdms.
#include <cstdio>
#include <cstring>

#include <dms/light_samples.h>
#include <dms/version.h>

int main() {
    dms::Vpl light{dms::VplType::Directional, {0, 0, 1}, {}, dms::RGB(2.f)};
    dms::ShadowRay ray;
    dms::RGB e = dms::VplIrradiance(light, {0, 0, 0}, {0, 0, 1}, 0.f, 1e-4f, &ray);
    if (e.g != 2.f || std::strcmp(dms::VersionString(), DMS_VERSION_STRING) != 0) {
        std::fprintf(stderr, "consumer: unexpected result\n");
        return 1;
    }
    std::printf("consumer linked against libdms %s\n", dms::VersionString());
    return 0;
}
