// CommonOptions validation and Method names (dms/multiple_scattering.h).
#include <dms/multiple_scattering.h>

#include <cmath>
#include <string>

namespace dms {

namespace {
bool Fail(std::string *why, const std::string &msg) {
    if (why) *why = msg;
    return false;
}
}  // namespace

bool CommonOptions::IsValid(std::string *why) const {
    if (!(sampleRadius >= 0) || !std::isfinite(sampleRadius))
        return Fail(why, "CommonOptions::sampleRadius must be >= 0 and finite (0: from the medium)");
    if (surfaceSamplesPerObject < 0)
        return Fail(why, "CommonOptions::surfaceSamplesPerObject must be >= 0 (0: use the radius)");
    if (!(radiusPerMfp > 0) || !std::isfinite(radiusPerMfp))
        return Fail(why, "CommonOptions::radiusPerMfp must be > 0 and finite");
    if (maxSurfaceSamples <= 0) return Fail(why, "CommonOptions::maxSurfaceSamples must be > 0");
    if (surfaceSamplesPerObject > maxSurfaceSamples)
        return Fail(why, "CommonOptions::surfaceSamplesPerObject exceeds maxSurfaceSamples");
    if (!(vplClampDistance >= 0) || !std::isfinite(vplClampDistance))
        return Fail(why, "CommonOptions::vplClampDistance must be >= 0 and finite");
    if (!(footprintSwitchTolerance > 0 && footprintSwitchTolerance < 1))
        return Fail(why, "CommonOptions::footprintSwitchTolerance must be in (0, 1)");
    if (exitNormalization != ExitNormalization::Jensen &&
        exitNormalization != ExitNormalization::Normalized)
        return Fail(why, "CommonOptions::exitNormalization is not a known value");
    if (kernelGeometry != KernelGeometry::Planar && kernelGeometry != KernelGeometry::Oriented)
        return Fail(why, "CommonOptions::kernelGeometry is not a known value");
    if (singleScatteringSamples < 1 || singleScatteringSamples > 1 << 16)
        return Fail(why, "CommonOptions::singleScatteringSamples must be in [1, 65536]");
    if (nthreads < 0) return Fail(why, "CommonOptions::nthreads must be >= 0 (0: all hardware threads)");
    return true;
}

bool ParseMethod(std::string_view name, Method *method) {
    struct Entry {
        std::string_view name;
        Method m;
    };
    static constexpr Entry kNames[] = {{"dms", Method::DualMatrix},
                                       {"jb", Method::JensenBuhler},
                                       {"arbree", Method::Arbree},
                                       {"reference", Method::Reference}};
    for (const Entry &e : kNames)
        if (e.name == name) {
            if (method) *method = e.m;
            return true;
        }
    return false;
}

const char *MethodName(Method m) {
    switch (m) {
    case Method::DualMatrix: return "dms";
    case Method::JensenBuhler: return "jb";
    case Method::Arbree: return "arbree";
    case Method::Reference: return "reference";
    }
    return "unknown";
}

}  // namespace dms
