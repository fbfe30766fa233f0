// image_png.cpp: PNG preview writing and PNG reading, with libpng's simplified API (which does
// its own setjmp error handling and reports failures in png_image::message).
#include "image_internal.h"

#include <png.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace dms::pbrt::detail {

Image ReadPng(const std::string &path, const ColorEncoding &encoding) {
    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str()))
        throw ImageError(path, std::string("cannot read PNG: ") + png.message);
    try {
        CheckReadDimensions(path, png.width, png.height, 3);
    } catch (...) {
        png_image_free(&png);
        throw;
    }
    png.format = PNG_FORMAT_RGB;  // 8-bit sRGB, alpha composited away by libpng
    std::vector<uint8_t> buf(PNG_IMAGE_SIZE(png));
    if (!png_image_finish_read(&png, nullptr, buf.data(), 0, nullptr)) {
        std::string msg = png.message;
        png_image_free(&png);
        throw ImageError(path, "cannot read PNG: " + msg);
    }
    Image img(int(png.width), int(png.height));
    float table[256];
    for (int i = 0; i < 256; ++i) table[i] = encoding.ToLinear(float(i) / 255.f);
    for (size_t i = 0; i < img.pixels.size(); ++i)
        img.pixels[i] = RGB(table[buf[3 * i]], table[buf[3 * i + 1]], table[buf[3 * i + 2]]);
    return img;
}

void WritePng(const Image &img, const std::string &file, const std::string &dest,
              const WriteOptions &opts) {
    std::vector<uint8_t> buf(size_t(img.width) * size_t(img.height) * 3);
    for (size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            float v = LinearToSrgb(img.pixels[i][c] * opts.exposure);
            buf[3 * i + size_t(c)] = uint8_t(std::lround(v * 255.f));
        }
    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    png.width = png_uint_32(img.width);
    png.height = png_uint_32(img.height);
    png.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&png, file.c_str(), 0, buf.data(), 0, nullptr)) {
        std::string msg = png.message;
        png_image_free(&png);
        throw ImageError(dest, "cannot write PNG: " + msg);
    }
}

}  // namespace dms::pbrt::detail
