// image.cpp: Image, ImageError, dispatch by extension and the atomic temporary file.
#include <dms_pbrt/image.h>

#include "image_internal.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dms::pbrt {

namespace {

std::string FormatBytes(double bytes) {
    std::ostringstream s;
    s.precision(3);
    if (bytes >= double(int64_t(1) << 30))
        s << bytes / double(int64_t(1) << 30) << " GiB";
    else
        s << bytes / double(1 << 20) << " MiB";
    return s.str();
}

}  // namespace

Image::Image(int w, int h, RGB fill) {
    std::string why;
    if (w == 0 || h == 0) {
        if (w < 0 || h < 0) throw std::invalid_argument("Image: negative size");
        width = w, height = h;
        return;
    }
    if (!ImageDimensionsOk(w, h, &why)) throw std::invalid_argument("Image: " + why);
    width = w, height = h;
    pixels.assign(size_t(w) * size_t(h), fill);
}

bool ImageDimensionsOk(int64_t w, int64_t h, std::string *why) {
    if (w <= 0 || h <= 0) {
        if (why)
            *why = std::to_string(w) + " x " + std::to_string(h) + " is not a valid image size";
        return false;
    }
    double bytes = double(w) * double(h) * double(sizeof(RGB));
    if (bytes > double(kMaxImageBytes) || w > (int64_t(1) << 30) || h > (int64_t(1) << 30)) {
        if (why)
            *why = std::to_string(w) + " x " + std::to_string(h) + " image needs " +
                   FormatBytes(bytes) + " (limit " + FormatBytes(double(kMaxImageBytes)) + ")";
        return false;
    }
    return true;
}

ImageError::ImageError(const std::string &file, const std::string &message)
    : std::runtime_error(file + ": error: " + message), file_(file), message_(message) {}

bool WriteOptions::IsValid(std::string *why) const {
    if (!(exposure > 0) || !std::isfinite(exposure)) {
        if (why) *why = "exposure must be finite and > 0 (got " + std::to_string(exposure) + ")";
        return false;
    }
    return true;
}

int64_t CountNonFinite(const Image &img) {
    int64_t n = 0;
    for (const RGB &c : img.pixels) n += IsFinite(c) ? 0 : 1;
    return n;
}

int64_t ReplaceNonFinite(Image &img, float replacement) {
    int64_t n = 0;
    for (RGB &c : img.pixels) {
        if (IsFinite(c)) continue;
        ++n;
        for (int i = 0; i < 3; ++i)
            if (!std::isfinite(c[i])) c[i] = replacement;
    }
    return n;
}

float LinearToSrgb(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 1;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

float SrgbToLinear(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 1;
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float ColorEncoding::ToLinear(float v) const {
    switch (kind) {
    case Kind::Srgb: return SrgbToLinear(v);
    case Kind::Linear: return v;
    case Kind::Gamma: return std::pow(v, gamma);
    }
    return v;
}

std::optional<ColorEncoding> ColorEncoding::Parse(const std::string &name) {
    ColorEncoding e;
    if (name == "sRGB") return e;
    if (name == "linear") {
        e.kind = Kind::Linear;
        return e;
    }
    if (name.rfind("gamma ", 0) == 0) {
        std::string g = name.substr(6);
        char *end = nullptr;
        float v = std::strtof(g.c_str(), &end);
        if (g.empty() || end != g.c_str() + g.size() || !std::isfinite(v) || !(v > 0))
            return std::nullopt;
        e.kind = Kind::Gamma;
        e.gamma = v;
        return e;
    }
    return std::nullopt;
}

Image ReadImage(const std::string &path) { return ReadImage(path, ColorEncoding{}); }

Image ReadImage(const std::string &path, const ColorEncoding &png) {
    std::string ext = detail::Extension(path);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw ImageError(path, "file not found");
    if (std::filesystem::is_directory(path, ec)) throw ImageError(path, "is a directory");
    if (ext == ".exr") return detail::ReadExr(path);
    if (ext == ".hdr" || ext == ".pic") return detail::ReadHdr(path);
    if (ext == ".pfm") return detail::ReadPfm(path);
    if (ext == ".png") return detail::ReadPng(path, png);
    throw ImageError(path, "unsupported image format \"" + ext +
                               "\" (supported: .exr, .hdr, .pic, .pfm, .png)");
}

void WriteImage(const Image &img, const std::string &path, const WriteOptions &opts) {
    std::string ext = detail::Extension(path), why;
    if (ext != ".exr" && ext != ".png" && ext != ".pfm")
        throw ImageError(path, "unsupported output format \"" + ext +
                                   "\" (supported: .exr, .png, .pfm)");
    if (!opts.IsValid(&why)) throw ImageError(path, why);
    if (img.width <= 0 || img.height <= 0 ||
        img.pixels.size() != size_t(img.width) * size_t(img.height))
        throw ImageError(path, "cannot write an empty or inconsistent image (" +
                                   std::to_string(img.width) + " x " + std::to_string(img.height) +
                                   ", " + std::to_string(img.pixels.size()) + " pixels)");
    if (int64_t n = CountNonFinite(img); n > 0)
        throw ImageError(path, "refusing to write an image with " + std::to_string(n) +
                                   " non-finite (NaN or Inf) pixels");
    detail::TempFile tmp(path);
    if (ext == ".exr")
        detail::WriteExr(img, tmp.Path(), path);
    else if (ext == ".pfm")
        detail::WritePfm(img, tmp.Path(), path);
    else
        detail::WritePng(img, tmp.Path(), path, opts);
    tmp.Commit();
}

namespace detail {

void CheckReadDimensions(const std::string &path, int64_t w, int64_t h,
                         int64_t scratchBytesPerPixel) {
    std::string why;
    if (!ImageDimensionsOk(w, h, &why)) throw ImageError(path, why);
    double bytes = double(w) * double(h) * double(int64_t(sizeof(RGB)) + scratchBytesPerPixel);
    if (bytes > double(kMaxImageBytes))
        throw ImageError(path, std::to_string(w) + " x " + std::to_string(h) +
                                   " image needs " + FormatBytes(bytes) + " to read (limit " +
                                   FormatBytes(double(kMaxImageBytes)) + ")");
}

std::string Extension(const std::string &path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

TempFile::TempFile(const std::string &dest) : dest_(dest) {
    std::filesystem::path p(dest);
    std::filesystem::path dir = p.parent_path();
    std::string name = p.filename().string();
    if (name.empty()) throw ImageError(dest, "output path has no file name");
    std::string templ = (dir / ("." + name + ".tmp-XXXXXX")).string();
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    int fd = mkstemp(buf.data());
    if (fd < 0)
        throw ImageError(dest, std::string("cannot create a temporary file in \"") +
                                   (dir.empty() ? std::string(".") : dir.string()) +
                                   "\": " + std::strerror(errno));
    fchmod(fd, 0644);
    close(fd);
    tmp_ = buf.data();
}

TempFile::~TempFile() {
    if (!committed_ && !tmp_.empty()) std::remove(tmp_.c_str());
}

void TempFile::Commit() {
    int fd = open(tmp_.c_str(), O_RDONLY);
    if (fd < 0 || fsync(fd) != 0) {
        int err = errno;
        if (fd >= 0) close(fd);
        throw ImageError(dest_, std::string("cannot flush the temporary file: ") +
                                    std::strerror(err));
    }
    close(fd);
    if (std::rename(tmp_.c_str(), dest_.c_str()) != 0)
        throw ImageError(dest_, std::string("cannot rename the temporary file into place: ") +
                                    std::strerror(errno));
    committed_ = true;
}

}  // namespace detail
}  // namespace dms::pbrt
