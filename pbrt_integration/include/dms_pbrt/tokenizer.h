// dms_pbrt/tokenizer.h: splits pbrt-v4 scene text into tokens.
//
// Tokens: '[' and ']'; double-quoted strings (one line, escapes \" \\ \n \t \b \f \r); bare words
// (directive names, numbers, true/false: any run of characters other than whitespace, quotes,
// brackets and '#'). '#' starts a comment to the end of the line. Lines and columns are 1-based
// (columns count bytes; a tab is one column).
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <dms_pbrt/file_loc.h>

namespace dms::pbrt {

struct Token {
    std::string_view text;  ///< raw text (strings keep their quotes); views the tokenizer's buffer
    int line = 0, column = 0;

    bool IsString() const { return !text.empty() && text[0] == '"'; }
    bool IsOpenBracket() const { return text == "["; }
    bool IsCloseBracket() const { return text == "]"; }
    bool IsWord() const { return !text.empty() && !IsString() && !IsOpenBracket() && !IsCloseBracket(); }
};

class Tokenizer {
  public:
    /// Tokenizes `contents` (copied); `filename` is used in locations and error messages.
    Tokenizer(std::string contents, std::string filename);

    /// Reads a whole file. Throws SceneError "path: error: ..." if it cannot be opened or read, is
    /// not a regular file, or is larger than `maxBytes`.
    static std::unique_ptr<Tokenizer> FromFile(const std::string &path, size_t maxBytes);

    /// The next token, or std::nullopt at the end. Throws SceneError (with position) for an
    /// unterminated string or a NUL/control byte outside strings and comments.
    std::optional<Token> Next();

    const std::string &Filename() const { return filename_; }
    FileLoc Loc(const Token &t) const { return FileLoc(filename_, t.line, t.column); }
    /// Location just after the last token (for "unexpected end of file").
    FileLoc EndLoc() const { return FileLoc(filename_, line_, column_); }

  private:
    std::string contents_;
    std::string filename_;
    size_t pos_ = 0;
    int line_ = 1, column_ = 1;
};

/// The value of a string token (quotes removed, escapes resolved). Throws SceneError at the
/// token for an unknown escape.
std::string DequoteString(const Token &t, const std::string &filename);

/// Reads a whole file into a string (binary). Throws SceneError "path: error: ..." as
/// Tokenizer::FromFile. Used for scene and PLY files.
std::string ReadFileLimited(const std::string &path, size_t maxBytes, const char *what);

/// Parses a number token (float syntax: [+-]digits[.digits][e[+-]digits], also ".5" and "5.").
/// std::nullopt if the text is not a number or overflows the double range ("inf"/"nan" are
/// rejected); underflow gives 0.
std::optional<double> ParseNumber(std::string_view text);

}  // namespace dms::pbrt
