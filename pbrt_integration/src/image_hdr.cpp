// image_hdr.cpp: Radiance RGBE (.hdr) reading and PFM reading/writing. Both decode from an
// in-memory copy of the file with every read bounds-checked.
#include "image_internal.h"

#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace dms::pbrt::detail {
namespace {

std::vector<uint8_t> ReadWholeFile(const std::string &path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw ImageError(path, std::string("cannot open: ") + std::strerror(errno));
    std::streamoff size = in.tellg();
    if (size < 0) throw ImageError(path, "cannot determine the file size");
    if (size > kMaxImageBytes)
        throw ImageError(path, "file is larger than the image memory limit");
    std::vector<uint8_t> data(static_cast<size_t>(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char *>(data.data()), size))
        throw ImageError(path, "read error");
    return data;
}

// Bounds-checked cursor over the file's bytes.
class Reader {
  public:
    Reader(const std::string &path, const std::vector<uint8_t> &data) : path_(path), d_(data) {}
    size_t Remaining() const { return d_.size() - pos_; }
    const uint8_t *Take(size_t n, const char *what) {
        if (Remaining() < n) throw ImageError(path_, std::string("truncated file (") + what + ")");
        const uint8_t *p = d_.data() + pos_;
        pos_ += n;
        return p;
    }
    uint8_t Byte(const char *what) { return *Take(1, what); }
    /// A text line without its '\n' (at most maxLen characters).
    std::string Line(size_t maxLen, const char *what) {
        std::string s;
        for (;;) {
            uint8_t c = Byte(what);
            if (c == '\n') return s;
            if (s.size() >= maxLen) throw ImageError(path_, std::string("overlong ") + what);
            s.push_back(char(c));
        }
    }
    /// Next whitespace-delimited token (skipping leading whitespace).
    std::string Token(const char *what) {
        while (Remaining() > 0 && std::isspace(d_[pos_])) ++pos_;
        std::string s;
        while (Remaining() > 0 && !std::isspace(d_[pos_]) && s.size() < 64)
            s.push_back(char(d_[pos_++]));
        if (s.empty()) throw ImageError(path_, std::string("truncated file (") + what + ")");
        return s;
    }
    const std::string &Path() const { return path_; }

  private:
    const std::string &path_;
    const std::vector<uint8_t> &d_;
    size_t pos_ = 0;
};

int64_t ParseInt(const std::string &path, const std::string &s, const char *what) {
    auto bad = [&] { return ImageError(path, std::string("bad ") + what + " \"" + s + "\""); };
    if (s.empty() || s.size() > 12) throw bad();
    int64_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') throw bad();
        v = v * 10 + (c - '0');
    }
    return v;
}

// ---- Radiance RGBE ----

struct HdrHeader {
    int64_t width = 0, height = 0;
    bool flipY = false;  // "+Y": rows stored bottom-up
};

HdrHeader ReadHdrHeader(Reader &rd) {
    const std::string &path = rd.Path();
    std::string magic = rd.Line(256, "header");
    if (magic.rfind("#?", 0) != 0)
        throw ImageError(path, "not a Radiance HDR file (no \"#?\" signature)");
    for (int lines = 0;; ++lines) {
        if (lines > 4096) throw ImageError(path, "header too long");
        std::string line = rd.Line(4096, "header");
        if (line.empty()) break;
        if (line.rfind("FORMAT=", 0) == 0 && line != "FORMAT=32-bit_rle_rgbe")
            throw ImageError(path, "unsupported " + line + " (only 32-bit_rle_rgbe)");
    }
    std::string res = rd.Line(128, "resolution line");
    // Expect "-Y H +X W" or "+Y H +X W".
    std::vector<std::string> tok;
    size_t i = 0;
    while (i < res.size() && tok.size() < 5) {
        while (i < res.size() && res[i] == ' ') ++i;
        size_t j = i;
        while (j < res.size() && res[j] != ' ') ++j;
        if (j > i) tok.push_back(res.substr(i, j - i));
        i = j;
    }
    if (tok.size() != 4 || (tok[0] != "-Y" && tok[0] != "+Y") || tok[2] != "+X")
        throw ImageError(path, "unsupported resolution line \"" + res +
                                   "\" (expected \"-Y height +X width\")");
    HdrHeader h;
    h.height = ParseInt(path, tok[1], "height");
    h.width = ParseInt(path, tok[3], "width");
    h.flipY = tok[0] == "+Y";
    return h;
}

// Flat pixels, with old-style run-length pixels (1, 1, 1, n) repeating the previous one.
void ReadFlatScanline(Reader &rd, int64_t w, uint8_t *out) {
    int shift = 0;
    int64_t x = 0;
    while (x < w) {
        const uint8_t *p = rd.Take(4, "pixel data");
        if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
            if (x == 0)
                throw ImageError(rd.Path(), "corrupt scanline (run without a previous pixel)");
            if (shift > 16) throw ImageError(rd.Path(), "corrupt scanline (run too long)");
            int64_t count = int64_t(p[3]) << shift;
            if (count > w - x)
                throw ImageError(rd.Path(), "corrupt scanline (run overflows the row)");
            for (int64_t k = 0; k < count; ++k, ++x) std::memcpy(out + 4 * x, out + 4 * (x - 1), 4);
            shift += 8;
        } else {
            std::memcpy(out + 4 * x, p, 4);
            ++x;
            shift = 0;
        }
    }
}

// New-style RLE: the 4 channels one after the other, each as runs and literal spans.
void ReadRleScanline(Reader &rd, int64_t w, uint8_t *out) {
    for (int c = 0; c < 4; ++c) {
        int64_t x = 0;
        while (x < w) {
            int count = rd.Byte("RLE data");
            if (count > 128) {
                count -= 128;
                if (count > w - x)
                    throw ImageError(rd.Path(), "corrupt RLE scanline (run overflows the row)");
                uint8_t v = rd.Byte("RLE data");
                for (int k = 0; k < count; ++k) out[4 * (x + k) + c] = v;
            } else {
                if (count == 0 || count > w - x)
                    throw ImageError(rd.Path(), "corrupt RLE scanline (bad literal count)");
                const uint8_t *p = rd.Take(size_t(count), "RLE data");
                for (int k = 0; k < count; ++k) out[4 * (x + k) + c] = p[k];
            }
            x += count;
        }
    }
}

void ReadHdrScanline(Reader &rd, int64_t w, uint8_t *out) {
    if (w < 8 || w > 0x7fff || rd.Remaining() < 4) return ReadFlatScanline(rd, w, out);
    const uint8_t *p = rd.Take(4, "scanline");
    if (p[0] == 2 && p[1] == 2 && (p[2] & 0x80) == 0) {
        if ((int64_t(p[2]) << 8 | p[3]) != w)
            throw ImageError(rd.Path(), "corrupt RLE scanline (length does not match the width)");
        return ReadRleScanline(rd, w, out);
    }
    std::memcpy(out, p, 4);  // an ordinary first pixel
    if (w > 1) ReadFlatScanline(rd, w - 1, out + 4);
}

RGB RgbeToRgb(const uint8_t *p) {
    if (p[3] == 0) return RGB(0);
    float f = std::ldexp(1.f, int(p[3]) - 136);
    return RGB(float(p[0]) * f, float(p[1]) * f, float(p[2]) * f);
}

// ---- PFM ----

float LoadFloat(const uint8_t *p, bool littleEndian) {
    uint32_t u;
    std::memcpy(&u, p, 4);
    if (littleEndian != (std::endian::native == std::endian::little))
        u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

}  // namespace

Image ReadHdr(const std::string &path) {
    std::vector<uint8_t> data = ReadWholeFile(path);
    Reader rd(path, data);
    HdrHeader h = ReadHdrHeader(rd);
    CheckReadDimensions(path, h.width, h.height, 0);
    Image img(int(h.width), int(h.height));
    std::vector<uint8_t> scan(size_t(h.width) * 4);
    for (int64_t y = 0; y < h.height; ++y) {
        ReadHdrScanline(rd, h.width, scan.data());
        int64_t row = h.flipY ? h.height - 1 - y : y;
        for (int64_t x = 0; x < h.width; ++x) img.At(int(x), int(row)) = RgbeToRgb(&scan[4 * x]);
    }
    return img;
}

Image ReadPfm(const std::string &path) {
    std::vector<uint8_t> data = ReadWholeFile(path);
    Reader rd(path, data);
    std::string magic = rd.Token("header");
    if (magic != "PF" && magic != "Pf")
        throw ImageError(path, "not a PFM file (no PF/Pf signature)");
    const int nc = magic == "PF" ? 3 : 1;
    int64_t w = ParseInt(path, rd.Token("header"), "width");
    int64_t h = ParseInt(path, rd.Token("header"), "height");
    std::string scaleStr = rd.Token("header");
    char *end = nullptr;
    double scale = std::strtod(scaleStr.c_str(), &end);
    if (end == scaleStr.c_str() || *end != '\0' || !std::isfinite(scale) || scale == 0)
        throw ImageError(path, "bad PFM scale \"" + scaleStr + "\"");
    rd.Take(1, "header");  // the single whitespace character before the data
    CheckReadDimensions(path, w, h, 0);
    const size_t need = size_t(w) * size_t(h) * size_t(nc) * 4;
    const uint8_t *p = rd.Take(need, "pixel data");
    const bool little = scale < 0;
    const float s = float(std::abs(scale));
    Image img{int(w), int(h)};
    for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < w; ++x) {
            const uint8_t *q = p + (size_t(y) * size_t(w) + size_t(x)) * size_t(nc) * 4;
            RGB c;
            for (int k = 0; k < 3; ++k) c[k] = LoadFloat(q + 4 * (nc == 3 ? k : 0), little) * s;
            img.At(int(x), int(h - 1 - y)) = c;  // PFM rows are bottom-up
        }
    return img;
}

void WritePfm(const Image &img, const std::string &file, const std::string &dest) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    std::string header = "PF\n" + std::to_string(img.width) + " " + std::to_string(img.height) +
                         "\n" + (std::endian::native == std::endian::little ? "-1" : "1") + "\n";
    out.write(header.data(), std::streamsize(header.size()));
    for (int y = img.height - 1; y >= 0; --y)
        for (int x = 0; x < img.width; ++x) {
            const RGB &c = img.At(x, y);
            float v[3] = {c.r, c.g, c.b};
            out.write(reinterpret_cast<const char *>(v), sizeof(v));
        }
    out.close();
    if (!out) throw ImageError(dest, std::string("cannot write PFM: ") + std::strerror(errno));
}

}  // namespace dms::pbrt::detail
