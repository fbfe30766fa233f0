// image_internal.h: pieces shared by the image readers and writers (not installed).
#pragma once

#include <dms_pbrt/image.h>

#include <string>

namespace dms::pbrt::detail {

/// Throws ImageError(path, ...) unless a w x h image plus `scratchBytesPerPixel` of reader
/// scratch per pixel fits in kMaxImageBytes.
void CheckReadDimensions(const std::string &path, int64_t w, int64_t h,
                         int64_t scratchBytesPerPixel);

/// Lower-cased extension including the dot ("" if none).
std::string Extension(const std::string &path);

/// A uniquely named temporary file beside `dest` (".<name>.tmp-XXXXXX" in dest's directory).
/// Commit() flushes it to disk and renames it over dest; if Commit() is not reached the
/// destructor removes it. Throws ImageError(dest, ...) on failure.
class TempFile {
  public:
    explicit TempFile(const std::string &dest);
    ~TempFile();
    TempFile(const TempFile &) = delete;
    TempFile &operator=(const TempFile &) = delete;
    const std::string &Path() const { return tmp_; }
    void Commit();

  private:
    std::string dest_, tmp_;
    bool committed_ = false;
};

Image ReadExr(const std::string &path);
Image ReadHdr(const std::string &path);
Image ReadPfm(const std::string &path);
Image ReadPng(const std::string &path, const ColorEncoding &encoding);
/// Write the image to `file` (a temporary); `dest` labels errors. Throw ImageError on failure.
void WriteExr(const Image &img, const std::string &file, const std::string &dest);
void WritePfm(const Image &img, const std::string &file, const std::string &dest);
void WritePng(const Image &img, const std::string &file, const std::string &dest,
              const WriteOptions &opts);

}  // namespace dms::pbrt::detail
