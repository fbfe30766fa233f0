// dms_pbrt/file_loc.h: source positions in scene files and the exception that carries them.
//
// Every error the scene parser and the host's Create() functions report about a scene is a
// SceneError. Its what() is one line in the compiler style that dms_render prints verbatim:
//     "scene.pbrt:12:5: error: unknown directive \"Foo\""   (with a position), or
//     "scene.pbrt: error: cannot open file"                  (no position: line <= 0).
#pragma once

#include <stdexcept>
#include <string>

namespace dms::pbrt {

/// A position in a scene (or PLY) file. Lines and columns are 1-based; line <= 0 means "no
/// position" (the whole file, or a value that came from the command line).
struct FileLoc {
    std::string filename;  ///< as given to the parser (not canonicalised); may be empty
    int line = 0;          ///< 1-based line, or 0 if unknown
    int column = 0;        ///< 1-based column (bytes), or 0 if unknown

    FileLoc() = default;
    FileLoc(std::string file, int l, int c) : filename(std::move(file)), line(l), column(c) {}

    bool HasPosition() const { return line > 0; }
    /// "file:line:col", or "file" when there is no position ("<unknown>" if the name is empty).
    std::string ToString() const {
        std::string f = filename.empty() ? std::string("<unknown>") : filename;
        if (!HasPosition()) return f;
        return f + ":" + std::to_string(line) + ":" + std::to_string(column > 0 ? column : 1);
    }
};

/// An error in a scene description, with where it is. what() is
/// "file:line:col: error: message" or "file: error: message" (see FileLoc::ToString()).
class SceneError : public std::runtime_error {
  public:
    SceneError(const FileLoc &loc, const std::string &message)
        : std::runtime_error(loc.ToString() + ": error: " + message), loc_(loc), message_(message) {}

    const FileLoc &Loc() const { return loc_; }
    /// The message without the location prefix.
    const std::string &Message() const { return message_; }

  private:
    FileLoc loc_;
    std::string message_;
};

}  // namespace dms::pbrt
