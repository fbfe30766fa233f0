// image_diff: compares two images of the same size (EXR, HDR, PFM): RMSE, mean of the
// reference, RMSE/mean, max absolute difference. usage: image_diff REFERENCE IMAGE
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include <dms_pbrt/image.h>

int main(int argc, char **argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: image_diff REFERENCE IMAGE\n");
        return 1;
    }
    try {
        dms::pbrt::Image ref = dms::pbrt::ReadImage(argv[1]);
        dms::pbrt::Image img = dms::pbrt::ReadImage(argv[2]);
        if (ref.width != img.width || ref.height != img.height) {
            std::fprintf(stderr, "image_diff: error: sizes differ (%dx%d vs %dx%d)\n", ref.width,
                         ref.height, img.width, img.height);
            return 1;
        }
        double se = 0, sum = 0, maxAbs = 0;
        for (size_t i = 0; i < ref.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                double d = double(img.pixels[i][c]) - ref.pixels[i][c];
                se += d * d;
                sum += ref.pixels[i][c];
                maxAbs = std::max(maxAbs, std::abs(d));
            }
        double n = 3.0 * ref.pixels.size();
        double rmse = std::sqrt(se / n), mean = sum / n;
        std::printf("rmse %.6g mean %.6g rmse/mean %.6g max_abs %.6g\n", rmse, mean,
                    mean > 0 ? rmse / mean : 0.0, maxAbs);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
