// image_regions: channel means of pixel rectangles of an image (EXR, HDR, PFM, PNG), for
// comparing regions (a shadow, a floor patch) between renderers.
// usage: image_regions IMAGE x0 y0 x1 y1 [x0 y0 x1 y1 ...]   (half-open [x0, x1) x [y0, y1),
// pixels, y down; prints "x0 y0 x1 y1 meanR meanG meanB" per rectangle)
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <dms_pbrt/image.h>

int main(int argc, char **argv) {
    if (argc < 6 || (argc - 2) % 4 != 0) {
        std::fprintf(stderr, "usage: image_regions IMAGE x0 y0 x1 y1 [x0 y0 x1 y1 ...]\n");
        return 1;
    }
    try {
        dms::pbrt::Image img = dms::pbrt::ReadImage(argv[1]);
        for (int a = 2; a + 3 < argc; a += 4) {
            int x0 = std::atoi(argv[a]), y0 = std::atoi(argv[a + 1]);
            int x1 = std::atoi(argv[a + 2]), y1 = std::atoi(argv[a + 3]);
            if (x0 < 0 || y0 < 0 || x1 > img.width || y1 > img.height || x0 >= x1 || y0 >= y1) {
                std::fprintf(stderr, "image_regions: error: rectangle %d %d %d %d outside the %dx%d image\n",
                             x0, y0, x1, y1, img.width, img.height);
                return 1;
            }
            double s[3] = {0, 0, 0};
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    for (int c = 0; c < 3; ++c) s[c] += img.pixels[size_t(y) * size_t(img.width) + size_t(x)][c];
            double n = double(x1 - x0) * double(y1 - y0);
            std::printf("%d %d %d %d %.6g %.6g %.6g\n", x0, y0, x1, y1, s[0] / n, s[1] / n, s[2] / n);
        }
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
