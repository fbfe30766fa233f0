// dms_pbrt/filter.h: pbrt-v4's pixel reconstruction filters ("PixelFilter"), as the film uses
// them: each eye ray's position in the pixel is drawn from the filter's distribution (filter
// importance sampling, as pbrt-v4's FilterSampler), so that a pixel is the filter-weighted
// average of the radiance around its centre and images line up with pbrt-v4's.
//
//   "gaussian" (pbrt-v4's default)  xradius, yradius (1.5), sigma (0.5):
//              f(x) = max(0, g(x) - g(radius)) with g the normal density of deviation sigma,
//              separable f(x) f(y)
//   "box"      xradius, yradius (0.5): constant
//   "triangle" xradius, yradius (2): max(0, radius - |x|), separable
// "mitchell" and "sinc" (which have negative lobes) are not implemented: the film uses the
// default gaussian instead, with a note naming the filter and its parameters. Other names are
// errors at the directive; radii and sigma must be positive and finite (errors at the
// parameter).
//
// Sampling: the 1D distributions are tabulated on 1024 intervals with f linear in each
// (exact for box and triangle), and inverted exactly for that piecewise-linear density.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <dms_pbrt/scene_description.h>

namespace dms::pbrt {

struct PixelFilterOptions {
    enum class Type { Box, Gaussian, Triangle };
    Type type = Type::Gaussian;
    float xRadius = 1.5f, yRadius = 1.5f;  ///< pixels
    float sigma = 0.5f;                    ///< gaussian only, pixels
    bool IsValid(std::string *why) const;
};

class PixelFilter {
  public:
    /// Throws std::invalid_argument if !options.IsValid().
    explicit PixelFilter(const PixelFilterOptions &options = {});
    /// Reads a PixelFilter entity (see the file comment); notes go to `notes`. Throws SceneError.
    /// ReportUnused is the caller's.
    static PixelFilter Create(const SceneEntity &entity, std::vector<std::string> *notes);

    /// f(x, y), x and y in pixels from the pixel centre.
    float Evaluate(float x, float y) const;
    /// The offset from the pixel centre (pixels) of the sample for u in [0, 1)^2, distributed
    /// proportionally to f; monotone in each coordinate (stratified u stay stratified).
    std::array<float, 2> Sample(float u0, float u1) const;

    const PixelFilterOptions &Options() const { return options_; }

  private:
    struct Table {
        float radius = 0;
        std::vector<double> f, cdf;  ///< at the 1025 nodes; cdf normalised to 1
        double Sample(double u) const;
    };
    double Evaluate1D(double x, float radius) const;
    Table MakeTable(float radius) const;

    PixelFilterOptions options_;
    Table x_, y_;
};

}  // namespace dms::pbrt
