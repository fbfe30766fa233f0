// dms_pbrt/render_job.h: the whole dms_render flow as one call: parse the scene, apply the
// command-line overrides, build the host scene, render with the chosen method, write the EXR
// (and PNG preview) atomically, write the stats JSON. dms_render only parses arguments.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dms::pbrt {

struct RenderJob {
    std::string sceneFile;   ///< empty: the bundled default scene (DefaultScenePath())
    std::string method;      ///< "dms" | "jb" | "arbree" | "reference"; empty: the scene's
    std::string outFile;     ///< .exr, .pfm or .png (only that file); empty: the film's
    bool png = false;        ///< also write a tonemapped PNG preview beside an .exr/.pfm
    int spp = 0;             ///< 0: the scene's pixelsamples
    int nthreads = 0;        ///< 0: all cores
    uint64_t seed = 0;
    std::vector<std::pair<std::string, std::string>> sets;  ///< --set name=value
    std::optional<std::array<float, 4>> cropWindow;         ///< x0 x1 y0 y1 in [0, 1]
    std::optional<std::array<int, 4>> pixelBounds;          ///< x0 x1 y0 y1 in pixels
    /// If set: the image's mean squared error against this image (.exr/.pfm/.hdr, same size as
    /// the written image) goes into RenderJobResult::mse and the stats JSON.
    std::string mseReference;
    std::string statsJson;   ///< empty: no stats file
    bool progress = true;    ///< progress bars on stderr (if it is a terminal)
    bool permissive = false; ///< unknown parameters become warnings
};

struct RenderJobResult {
    std::vector<std::string> written;  ///< files written, in order
    std::vector<std::string> warnings;
    std::string summary;               ///< a short timing summary, one stage per line
    double totalSeconds = 0;
    int64_t nonfinite = 0;
    std::optional<double> mse;         ///< against RenderJob::mseReference, over pixels and RGB
    std::string statsJson;             ///< the stats as JSON text (what --stats-json writes)
};

/// The bundled default scene: the installed copy (<prefix>/share/dms/scenes/default.pbrt,
/// found relative to the running executable) or the source tree's data/scenes/default.pbrt.
std::string DefaultScenePath();

/// Runs the job. Throws SceneError ("file:line:col: error: ..."), ImageError or
/// std::runtime_error/std::invalid_argument ("...: error: ..." ready to print); on any failure no
/// output file is created or changed.
RenderJobResult RunRenderJob(const RenderJob &job,
                             const std::function<void(const std::string &)> &warn = {});

}  // namespace dms::pbrt
