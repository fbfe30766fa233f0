// Rendering a scene file through the host's whole dms_render flow (RunRenderJob) from a test or
// a benchmark, and reading the image back.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <dms_pbrt/image.h>
#include <dms_pbrt/render_job.h>

namespace dms_test {

/// Renders `sceneFile` with `method` and the integrator parameter overrides `sets` (as
/// `dms_render --set`) plus "diffuseshading exact", writes `outFile` (an image path, e.g. .exr)
/// and returns the image read back from it. No progress output.
inline dms::pbrt::Image RenderSceneFile(const std::string &sceneFile, const std::string &method,
                                        const std::string &outFile, uint64_t seed,
                                        std::vector<std::pair<std::string, std::string>> sets = {}) {
    dms::pbrt::RenderJob job;
    job.sceneFile = sceneFile;
    job.method = method;
    job.outFile = outFile;
    job.progress = false;
    job.seed = seed;
    job.sets = std::move(sets);
    job.sets.emplace_back("diffuseshading", "exact");
    dms::pbrt::RunRenderJob(job);
    return dms::pbrt::ReadImage(job.outFile);
}

}  // namespace dms_test
