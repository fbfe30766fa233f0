#include <dms_pbrt/tokenizer.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace dms::pbrt {

std::string ReadFileLimited(const std::string &path, size_t maxBytes, const char *what) {
    namespace fs = std::filesystem;
    FileLoc loc(path, 0, 0);
    std::error_code ec;
    fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st))
        throw SceneError(loc, std::string("cannot open ") + what + ": no such file");
    if (fs::is_directory(st))
        throw SceneError(loc, std::string("cannot read ") + what + ": is a directory");
    if (!fs::is_regular_file(st))  // devices, FIFOs: could block or never end
        throw SceneError(loc, std::string("cannot read ") + what + ": not a regular file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(loc, std::string("cannot open ") + what + ": " + std::strerror(errno));
    if (fs::is_regular_file(st)) {
        uintmax_t size = fs::file_size(path, ec);
        if (!ec && size > maxBytes)
            throw SceneError(loc, std::string(what) + " is " + std::to_string(size) +
                                      " bytes, more than the limit of " +
                                      std::to_string(maxBytes) + " bytes");
    }
    std::string data;
    char buf[1 << 16];
    while (in) {
        in.read(buf, sizeof(buf));
        std::streamsize n = in.gcount();
        if (n <= 0) break;
        if (data.size() + size_t(n) > maxBytes)
            throw SceneError(loc, std::string(what) + " is larger than the limit of " +
                                      std::to_string(maxBytes) + " bytes");
        data.append(buf, size_t(n));
    }
    if (in.bad()) throw SceneError(loc, std::string("error reading ") + what);
    return data;
}

Tokenizer::Tokenizer(std::string contents, std::string filename)
    : contents_(std::move(contents)), filename_(std::move(filename)) {
    // Skip a UTF-8 byte order mark.
    if (contents_.size() >= 3 && (unsigned char)contents_[0] == 0xEF &&
        (unsigned char)contents_[1] == 0xBB && (unsigned char)contents_[2] == 0xBF)
        pos_ = 3;
}

std::unique_ptr<Tokenizer> Tokenizer::FromFile(const std::string &path, size_t maxBytes) {
    return std::make_unique<Tokenizer>(ReadFileLimited(path, maxBytes, "scene file"), path);
}

std::optional<Token> Tokenizer::Next() {
    const size_t n = contents_.size();
    while (pos_ < n) {
        char c = contents_[pos_];
        if (c == '\n') {
            ++pos_;
            ++line_;
            column_ = 1;
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            ++pos_;
            ++column_;
            continue;
        }
        if (c == '#') {
            while (pos_ < n && contents_[pos_] != '\n') ++pos_;
            continue;
        }
        Token t;
        t.line = line_;
        t.column = column_;
        size_t start = pos_;
        if (c == '[' || c == ']') {
            ++pos_;
            ++column_;
            t.text = std::string_view(contents_).substr(start, 1);
            return t;
        }
        if (c == '"') {
            ++pos_;
            ++column_;
            while (true) {
                if (pos_ >= n || contents_[pos_] == '\n')
                    throw SceneError(Loc(t), "unterminated string");
                char d = contents_[pos_];
                if (d == '\\') {
                    if (pos_ + 1 >= n || contents_[pos_ + 1] == '\n')
                        throw SceneError(Loc(t), "unterminated string");
                    pos_ += 2;
                    column_ += 2;
                    continue;
                }
                ++pos_;
                ++column_;
                if (d == '"') break;
            }
            t.text = std::string_view(contents_).substr(start, pos_ - start);
            return t;
        }
        if ((unsigned char)c < 0x20 || c == 0x7f)
            throw SceneError(Loc(t), "unexpected control character (byte " +
                                         std::to_string(int((unsigned char)c)) +
                                         "); is this a text scene file?");
        while (pos_ < n) {
            char d = contents_[pos_];
            if (d == ' ' || d == '\t' || d == '\r' || d == '\n' || d == '\f' || d == '\v' ||
                d == '"' || d == '[' || d == ']' || d == '#' || (unsigned char)d < 0x20)
                break;
            ++pos_;
            ++column_;
        }
        t.text = std::string_view(contents_).substr(start, pos_ - start);
        return t;
    }
    return std::nullopt;
}

std::string DequoteString(const Token &t, const std::string &filename) {
    std::string out;
    std::string_view s = t.text.substr(1, t.text.size() - 2);
    out.reserve(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
        char c = s[i];
        if (c != '\\') {
            out += c;
            continue;
        }
        ++i;
        switch (s[i]) {
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case '\\': out += '\\'; break;
        case '\'': out += '\''; break;
        case '"': out += '"'; break;
        default:
            throw SceneError(FileLoc(filename, t.line, t.column + int(i)),
                             std::string("unknown escape sequence \"\\") + s[i] + "\" in string");
        }
    }
    return out;
}

std::optional<double> ParseNumber(std::string_view text) {
    const char *b = text.data(), *e = text.data() + text.size();
    if (b != e && *b == '+') ++b;
    const char *d = (b != e && *b == '-') ? b + 1 : b;
    if (d == e || !((*d >= '0' && *d <= '9') || *d == '.')) return std::nullopt;
    double v = 0;
    auto r = std::from_chars(b, e, v, std::chars_format::general);
    if (r.ptr != e) return std::nullopt;
    if (r.ec == std::errc::result_out_of_range) {
        std::string tmp(b, e);
        errno = 0;
        double s = std::strtod(tmp.c_str(), nullptr);
        if (!std::isfinite(s) || std::abs(s) >= HUGE_VAL) return std::nullopt;
        return s;  // underflow: 0 or a denormal
    }
    if (r.ec != std::errc() || !std::isfinite(v)) return std::nullopt;
    return v;
}

}  // namespace dms::pbrt
