// image_exr.cpp: OpenEXR reading (generic FrameBuffer API, float slices) and writing.
#include "image_internal.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>

#include <exception>
#include <string>
#include <vector>

namespace dms::pbrt::detail {
namespace {

std::string ChannelNames(const Imf::ChannelList &channels) {
    std::string s;
    for (auto it = channels.begin(); it != channels.end(); ++it) {
        if (!s.empty()) s += ", ";
        s += it.name();
    }
    return s.empty() ? "none" : s;
}

// Luminance/chroma files (Y, RY, BY, subsampled): let RgbaInputFile convert them.
Image ReadExrLuminanceChroma(const std::string &path, int64_t w, int64_t h) {
    CheckReadDimensions(path, w, h, int64_t(sizeof(Imf::Rgba)));
    Imf::RgbaInputFile file(path.c_str());
    const Imath::Box2i dw = file.dataWindow();
    std::vector<Imf::Rgba> buf(size_t(w) * size_t(h));
    // Base pointer so that pixel (dw.min.x, dw.min.y) lands at buf[0].
    file.setFrameBuffer(buf.data() - dw.min.x - int64_t(dw.min.y) * w, 1, size_t(w));
    file.readPixels(dw.min.y, dw.max.y);
    Image img{int(w), int(h)};
    for (size_t i = 0; i < buf.size(); ++i)
        img.pixels[i] = RGB(float(buf[i].r), float(buf[i].g), float(buf[i].b));
    return img;
}

Image ReadExrImpl(const std::string &path) {
    Imf::InputFile file(path.c_str());
    const Imf::Header &header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w = int64_t(dw.max.x) - int64_t(dw.min.x) + 1;
    const int64_t h = int64_t(dw.max.y) - int64_t(dw.min.y) + 1;
    const Imf::ChannelList &channels = header.channels();
    const Imf::Channel *r = channels.findChannel("R"), *g = channels.findChannel("G"),
                       *b = channels.findChannel("B"), *y = channels.findChannel("Y");
    const bool hasChroma = channels.findChannel("RY") || channels.findChannel("BY");
    if (!(r && g && b) && y && hasChroma) return ReadExrLuminanceChroma(path, w, h);
    if (!(r && g && b) && !y)
        throw ImageError(path, "no R, G, B or Y channels (channels: " + ChannelNames(channels) +
                                   ")");
    for (const Imf::Channel *c : {r, g, b, y})
        if (c && (c->xSampling != 1 || c->ySampling != 1))
            throw ImageError(path, "subsampled R/G/B/Y channels are not supported");
    CheckReadDimensions(path, w, h, 0);
    Image img{int(w), int(h)};
    Imf::FrameBuffer fb;
    const size_t xs = sizeof(RGB), ys = sizeof(RGB) * size_t(w);
    char *base = reinterpret_cast<char *>(img.pixels.data());
    if (r && g && b) {
        fb.insert("R", Imf::Slice::Make(Imf::FLOAT, base, dw, xs, ys));
        fb.insert("G", Imf::Slice::Make(Imf::FLOAT, base + sizeof(float), dw, xs, ys));
        fb.insert("B", Imf::Slice::Make(Imf::FLOAT, base + 2 * sizeof(float), dw, xs, ys));
    } else {
        fb.insert("Y", Imf::Slice::Make(Imf::FLOAT, base, dw, xs, ys));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    if (!(r && g && b))
        for (RGB &c : img.pixels) c.g = c.b = c.r;
    return img;
}

}  // namespace

Image ReadExr(const std::string &path) {
    try {
        return ReadExrImpl(path);
    } catch (const ImageError &) {
        throw;
    } catch (const std::bad_alloc &) {
        throw ImageError(path, "out of memory while reading the EXR file");
    } catch (const std::exception &e) {
        throw ImageError(path, std::string("cannot read EXR: ") + e.what());
    }
}

void WriteExr(const Image &img, const std::string &file, const std::string &dest) {
    try {
        Imf::Header header(img.width, img.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const char *c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(RGB), ys = sizeof(RGB) * size_t(img.width);
        // OpenEXR's Slice takes a non-const pointer; writing only reads through it.
        char *base = const_cast<char *>(reinterpret_cast<const char *>(img.pixels.data()));
        fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
        fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
        fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
        Imf::OutputFile out(file.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(img.height);
    } catch (const std::exception &e) {
        throw ImageError(dest, std::string("cannot write EXR: ") + e.what());
    }
}

}  // namespace dms::pbrt::detail
