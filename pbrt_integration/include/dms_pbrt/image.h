// dms_pbrt/image.h: RGB float images and their files (OpenEXR, Radiance .hdr, PFM, PNG).
//
// Conventions: pixels are linear RGB (sRGB / Rec. 709 primaries), row-major, y down from the top
// (row 0 is the top of the picture, as in EXR and PNG files; PFM's bottom-up rows are flipped on
// read and write). Readers are bounds- and size-checked: a missing, truncated or corrupt file,
// or one whose decoded size would exceed kMaxImageBytes, throws ImageError; they never crash and
// never allocate more than the limit. Writers are atomic (temporary file in the destination's
// directory, then rename): on failure the destination is untouched and no temporary is left.
#pragma once

#include <dms/spectrum.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dms::pbrt {

/// Largest decoded image any reader or the film will allocate (bytes of RGB float pixels plus
/// the reader's scratch buffers): 1 GiB.
inline constexpr int64_t kMaxImageBytes = int64_t(1) << 30;

struct Image {
    int width = 0, height = 0;
    std::vector<RGB> pixels;  ///< width * height, row-major, y down from the top

    Image() = default;
    /// A width x height image filled with `fill`. Throws std::invalid_argument on negative sizes
    /// or when the pixels would exceed kMaxImageBytes (the message states the memory).
    Image(int width, int height, RGB fill = RGB(0));

    /// Pixel (x, y), 0 <= x < width, 0 <= y < height (unchecked).
    RGB &At(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    const RGB &At(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    bool Empty() const { return width <= 0 || height <= 0; }
};

/// True if a width x height RGB float image fits in kMaxImageBytes; otherwise false and `*why`
/// (if non-null) says the memory it would need, e.g. "1000000 x 1000000 image needs 11176 GiB
/// (limit 1 GiB)". Non-positive sizes are refused too.
bool ImageDimensionsOk(int64_t width, int64_t height, std::string *why);

/// Error reading or writing an image file. what() is "file: error: message" (issue 8's format
/// for errors without a position); File() and Message() give the parts.
class ImageError : public std::runtime_error {
  public:
    ImageError(const std::string &file, const std::string &message);
    const std::string &File() const { return file_; }
    const std::string &Message() const { return message_; }

  private:
    std::string file_, message_;
};

/// Reads an image, chosen by the (case-insensitive) extension:
/// - .exr: OpenEXR, scanline or tiled, half/float/uint channels; R,G,B (A ignored), or Y only
///   (grey), or luminance/chroma (Y, RY, BY). The data window is the image (its origin dropped).
/// - .hdr / .pic: Radiance RGBE ("#?RADIANCE" or "#?RGBE" header, FORMAT=32-bit_rle_rgbe), flat,
///   old-style RLE and new-style (per-channel) RLE scanlines; "-Y h +X w" (or "+Y h +X w",
///   flipped) orientation. Value = mantissa * 2^(e - 136) (EXPOSURE lines are ignored).
/// - .pfm: Portable Float Map, "PF" (RGB) or "Pf" (grey), either byte order.
/// - .png: 8/16-bit PNG via libpng, sRGB-decoded to linear (alpha ignored).
/// Values are returned as stored (EXR/PFM may contain NaN/Inf or negatives: see CountNonFinite).
/// Throws ImageError(path, ...) on any failure.
Image ReadImage(const std::string &path);

/// How the 8-bit values v in [0, 1] of a PNG become linear values (pbrt-v4's image texture
/// "encoding"): "sRGB" (IEC 61966-2-1 decoding, the default for PNG), "linear" (v) or
/// "gamma g" (v^g, g > 0 finite). Float formats (EXR, HDR, PFM) are linear and ignore it.
struct ColorEncoding {
    enum class Kind { Srgb, Linear, Gamma };
    Kind kind = Kind::Srgb;
    float gamma = 2.2f;
    float ToLinear(float v) const;
    /// "sRGB", "linear" or "gamma <g>" (pbrt-v4 spelling); std::nullopt for anything else.
    static std::optional<ColorEncoding> Parse(const std::string &name);
};

/// ReadImage, with PNG values decoded by `png` instead of sRGB.
Image ReadImage(const std::string &path, const ColorEncoding &png);

struct WriteOptions {
    /// PNG only: linear values are multiplied by this, clamped to [0,1], encoded with the sRGB
    /// OETF and rounded to 8 bits. Must be finite and > 0.
    float exposure = 1;
    bool IsValid(std::string *why) const;
};

/// Writes `img` by extension: .exr (linear float RGB, ZIP compression), .pfm (linear float RGB),
/// .png (tonemapped 8-bit sRGB preview, see WriteOptions). Atomic: written to a temporary file in
/// the same directory, flushed (fsync), then renamed over `path`; the new file has mode 0644.
/// Refuses (ImageError, nothing written)
/// empty images, pixels.size() != width*height, invalid options and any non-finite pixel (the
/// renderer counts and replaces them first: CountNonFinite / ReplaceNonFinite).
void WriteImage(const Image &img, const std::string &path, const WriteOptions &opts = {});

/// Number of pixels with at least one NaN or infinite channel.
int64_t CountNonFinite(const Image &img);
/// Sets every channel that is NaN or infinite to `replacement` (default 0); returns the number
/// of pixels changed (same count as CountNonFinite before the call).
int64_t ReplaceNonFinite(Image &img, float replacement = 0.f);

/// Linear <-> sRGB transfer functions (IEC 61966-2-1), on [0,1].
float LinearToSrgb(float v);
float SrgbToLinear(float v);

}  // namespace dms::pbrt
