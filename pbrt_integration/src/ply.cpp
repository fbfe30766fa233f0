#include <dms_pbrt/ply.h>

#include <cstdio>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <optional>

#include <zlib.h>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/tokenizer.h>

namespace dms::pbrt {
namespace {

enum class PType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<PType> ParseType(std::string_view s) {
    if (s == "char" || s == "int8") return PType::Int8;
    if (s == "uchar" || s == "uint8") return PType::UInt8;
    if (s == "short" || s == "int16") return PType::Int16;
    if (s == "ushort" || s == "uint16") return PType::UInt16;
    if (s == "int" || s == "int32") return PType::Int32;
    if (s == "uint" || s == "uint32") return PType::UInt32;
    if (s == "float" || s == "float32") return PType::Float32;
    if (s == "double" || s == "float64") return PType::Float64;
    return std::nullopt;
}

size_t TypeSize(PType t) {
    switch (t) {
    case PType::Int8: case PType::UInt8: return 1;
    case PType::Int16: case PType::UInt16: return 2;
    case PType::Int32: case PType::UInt32: case PType::Float32: return 4;
    case PType::Float64: return 8;
    }
    return 1;
}

bool IsIntegral(PType t) { return t != PType::Float32 && t != PType::Float64; }

struct Property {
    std::string name;
    bool isList = false;
    PType type = PType::Float32;       // value type (item type for lists)
    PType countType = PType::UInt8;    // lists only
};

struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> props;
    int line = 0;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

std::vector<std::string_view> SplitWords(std::string_view line) {
    std::vector<std::string_view> w;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        size_t s = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > s) w.push_back(line.substr(s, i - s));
    }
    return w;
}

// Reads values from the data section, either binary or ASCII, with bounds checks.
class DataReader {
  public:
    DataReader(std::string_view data, size_t pos, Format fmt, const std::string &file, int line)
        : d_(data), pos_(pos), fmt_(fmt), file_(file), line_(line) {}

    size_t Remaining() const { return d_.size() - pos_; }

    // Returns the value as double; for integral types the exact integer.
    double Read(PType t) {
        if (fmt_ == Format::Ascii) return ReadAscii(t);
        size_t sz = TypeSize(t);
        if (Remaining() < sz) Fail("unexpected end of file (truncated binary data)");
        unsigned char b[8];
        std::memcpy(b, d_.data() + pos_, sz);
        pos_ += sz;
        bool fileLittle = fmt_ == Format::BinaryLE;
        if (fileLittle != (std::endian::native == std::endian::little)) std::reverse(b, b + sz);
        switch (t) {
        case PType::Int8: { int8_t v; std::memcpy(&v, b, 1); return v; }
        case PType::UInt8: return b[0];
        case PType::Int16: { int16_t v; std::memcpy(&v, b, 2); return v; }
        case PType::UInt16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
        case PType::Int32: { int32_t v; std::memcpy(&v, b, 4); return v; }
        case PType::UInt32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
        case PType::Float32: { float v; std::memcpy(&v, b, 4); return v; }
        case PType::Float64: { double v; std::memcpy(&v, b, 8); return v; }
        }
        return 0;
    }

    [[noreturn]] void Fail(const std::string &msg) const {
        if (fmt_ == Format::Ascii) throw SceneError(FileLoc(file_, line_, col_), msg);
        throw SceneError(FileLoc(file_, 0, 0), msg + " at byte offset " + std::to_string(pos_));
    }

  private:
    double ReadAscii(PType t) {
        while (pos_ < d_.size()) {
            char c = d_[pos_];
            if (c == '\n') { ++line_; lineStart_ = pos_ + 1; ++pos_; }
            else if (c == ' ' || c == '\t' || c == '\r') ++pos_;
            else break;
        }
        col_ = int(pos_ - lineStart_) + 1;
        if (pos_ >= d_.size()) Fail("unexpected end of file (truncated ASCII data)");
        size_t s = pos_;
        while (pos_ < d_.size() && d_[pos_] != ' ' && d_[pos_] != '\t' && d_[pos_] != '\r' &&
               d_[pos_] != '\n')
            ++pos_;
        std::string_view tok = d_.substr(s, pos_ - s);
        std::optional<double> v = ParseNumber(tok);
        if (!v) Fail("invalid number \"" + std::string(tok.substr(0, 40)) + "\" in PLY data");
        if (IsIntegral(t) && *v != std::floor(*v))
            Fail("non-integer value \"" + std::string(tok.substr(0, 40)) +
                 "\" for an integer property");
        return *v;
    }

    std::string_view d_;
    size_t pos_;
    Format fmt_;
    const std::string &file_;
    int line_;
    size_t lineStart_ = 0;
    int col_ = 1;

  public:
    void SetLineStart(size_t s) { lineStart_ = s; }
};

}  // namespace

PlyMesh ParsePly(std::string_view data, const std::string &filename, const PlyOptions &opts) {
    auto fail = [&](int line, const std::string &msg) -> SceneError {
        return SceneError(FileLoc(filename, line, line > 0 ? 1 : 0), msg);
    };
    if (data.size() >= 2 && (unsigned char)data[0] == 0x1f && (unsigned char)data[1] == 0x8b)
        throw fail(0, "gzip-compressed PLY is not supported (decompress it first)");
    if (data.empty()) throw fail(0, "not a PLY file (empty file)");
    // ---- header ----
    size_t pos = 0;
    int line = 0;
    Format fmt = Format::Ascii;
    bool haveFormat = false, ended = false;
    std::vector<Element> elements;
    while (pos < data.size()) {
        size_t eol = data.find('\n', pos);
        if (eol == std::string_view::npos) eol = data.size();
        std::string_view ln = data.substr(pos, eol - pos);
        pos = std::min(eol + 1, data.size());
        ++line;
        if (ln.size() > 4096) throw fail(line, "PLY header line too long (corrupt header?)");
        std::vector<std::string_view> w = SplitWords(ln);
        if (line == 1) {
            if (w.size() != 1 || w[0] != "ply") throw fail(1, "not a PLY file (missing \"ply\" magic)");
            continue;
        }
        if (w.empty()) continue;
        if (w[0] == "comment" || w[0] == "obj_info") continue;
        if (w[0] == "format") {
            if (w.size() != 3 || w[2] != "1.0") throw fail(line, "bad PLY format line");
            if (w[1] == "ascii") fmt = Format::Ascii;
            else if (w[1] == "binary_little_endian") fmt = Format::BinaryLE;
            else if (w[1] == "binary_big_endian") fmt = Format::BinaryBE;
            else throw fail(line, "unknown PLY format \"" + std::string(w[1]) + "\"");
            haveFormat = true;
        } else if (w[0] == "element") {
            if (w.size() != 3) throw fail(line, "bad PLY element line");
            Element e;
            e.name = std::string(w[1]);
            e.line = line;
            auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
            if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size())
                throw fail(line, "bad element count \"" + std::string(w[2]) + "\"");
            elements.push_back(std::move(e));
        } else if (w[0] == "property") {
            if (elements.empty()) throw fail(line, "PLY property before any element");
            Property p;
            if (w.size() == 5 && w[1] == "list") {
                auto ct = ParseType(w[2]), it = ParseType(w[3]);
                if (!ct || !it) throw fail(line, "unknown PLY property type");
                if (!IsIntegral(*ct)) throw fail(line, "PLY list count type must be an integer type");
                p.isList = true;
                p.countType = *ct;
                p.type = *it;
                p.name = std::string(w[4]);
            } else if (w.size() == 3) {
                auto t = ParseType(w[1]);
                if (!t) throw fail(line, "unknown PLY property type \"" + std::string(w[1]) + "\"");
                p.type = *t;
                p.name = std::string(w[2]);
            } else {
                throw fail(line, "bad PLY property line");
            }
            elements.back().props.push_back(p);
        } else if (w[0] == "end_header") {
            ended = true;
            break;
        } else {
            throw fail(line, "unexpected PLY header line \"" + std::string(ln.substr(0, 40)) + "\"");
        }
    }
    if (!ended) throw fail(0, "truncated or corrupt PLY header (no end_header)");
    if (!haveFormat) throw fail(0, "PLY header has no format line");

    // ---- find vertex/face layout ----
    const Element *vertexEl = nullptr, *faceEl = nullptr;
    for (const Element &e : elements) {
        if (e.name == "vertex") {
            if (vertexEl) throw fail(e.line, "PLY has two \"vertex\" elements");
            vertexEl = &e;
        } else if (e.name == "face") {
            if (faceEl) throw fail(e.line, "PLY has two \"face\" elements");
            faceEl = &e;
        }
    }
    if (!vertexEl) throw fail(0, "PLY has no \"vertex\" element");
    if (vertexEl->count > opts.maxVertices)
        throw fail(vertexEl->line, "PLY declares " + std::to_string(vertexEl->count) +
                                       " vertices, more than the limit of " +
                                       std::to_string(opts.maxVertices));
    if (faceEl && faceEl->count > opts.maxFaces)
        throw fail(faceEl->line, "PLY declares " + std::to_string(faceEl->count) +
                                     " faces, more than the limit of " +
                                     std::to_string(opts.maxFaces));
    auto findProp = [](const Element &e, const char *a, const char *b = nullptr,
                       const char *c = nullptr) -> int {
        for (size_t i = 0; i < e.props.size(); ++i) {
            const std::string &n = e.props[i].name;
            if (n == a || (b && n == b) || (c && n == c)) return int(i);
        }
        return -1;
    };
    int ix = findProp(*vertexEl, "x"), iy = findProp(*vertexEl, "y"), iz = findProp(*vertexEl, "z");
    if (ix < 0 || iy < 0 || iz < 0) throw fail(vertexEl->line, "PLY vertex element lacks x, y or z");
    int inx = findProp(*vertexEl, "nx"), iny = findProp(*vertexEl, "ny"), inz = findProp(*vertexEl, "nz");
    bool hasN = inx >= 0 && iny >= 0 && inz >= 0;
    int iu = findProp(*vertexEl, "u", "s", "texture_u");
    int iv = findProp(*vertexEl, "v", "t", "texture_v");
    if (iu < 0) iu = findProp(*vertexEl, "texture_s");
    if (iv < 0) iv = findProp(*vertexEl, "texture_t");
    bool hasUV = iu >= 0 && iv >= 0;
    for (int i : {ix, iy, iz, hasN ? inx : ix, hasN ? iny : ix, hasN ? inz : ix, hasUV ? iu : ix,
                  hasUV ? iv : ix})
        if (vertexEl->props[size_t(i)].isList)
            throw fail(vertexEl->line, "PLY vertex property \"" + vertexEl->props[size_t(i)].name +
                                           "\" must not be a list");
    int ifi = -1;
    if (faceEl) {
        ifi = findProp(*faceEl, "vertex_indices", "vertex_index");
        if (ifi < 0 || !faceEl->props[size_t(ifi)].isList)
            throw fail(faceEl->line, "PLY face element lacks a \"vertex_indices\" list");
        if (!IsIntegral(faceEl->props[size_t(ifi)].type))
            throw fail(faceEl->line, "PLY vertex_indices must have an integer item type");
    }

    // ---- sizes vs file size, before any allocation ----
    const size_t remaining = data.size() - pos;
    {
        long double need = 0;
        for (const Element &e : elements) {
            size_t minBytes = 0;
            for (const Property &p : e.props) {
                if (fmt == Format::Ascii) minBytes += 2;
                else minBytes += p.isList ? TypeSize(p.countType) : TypeSize(p.type);
            }
            need += (long double)e.count * (long double)minBytes;
        }
        if (fmt == Format::Ascii) need -= 1;  // the last value needs no separator
        if (need > (long double)remaining)
            throw fail(0, "PLY header declares more data than the file holds (needs at least " +
                              std::to_string((unsigned long long)std::min<long double>(need, 1e19L)) +
                              " bytes after the header, file has " + std::to_string(remaining) +
                              "): truncated or corrupt");
    }

    PlyMesh mesh;
    const size_t nv = size_t(vertexEl->count);
    mesh.p.resize(nv);
    if (hasN) mesh.n.resize(nv);
    if (hasUV) mesh.uv.resize(nv);
    DataReader rd(data, pos, fmt, filename, line + 1);
    rd.SetLineStart(pos);
    std::vector<double> vals;
    for (const Element &e : elements) {
        const bool isV = &e == vertexEl, isF = &e == faceEl;
        if (isF) {
            const Property &fp = e.props[size_t(ifi)];
            size_t perTri = TypeSize(fp.countType) + 3 * TypeSize(fp.type);
            size_t maxTris = fmt == Format::Ascii ? remaining / 8 : remaining / perTri;
            mesh.indices.reserve(std::min<size_t>(size_t(e.count), maxTris) * 3);
        }
        vals.resize(e.props.size());
        if (e.props.empty()) continue;  // no data at all (the count may be huge: don't loop)
        for (uint64_t k = 0; k < e.count; ++k) {
            for (size_t j = 0; j < e.props.size(); ++j) {
                const Property &p = e.props[j];
                if (!p.isList) {
                    vals[j] = rd.Read(p.type);
                    continue;
                }
                double cnt = rd.Read(p.countType);
                if (cnt < 0) rd.Fail("negative list length in element \"" + e.name + "\"");
                // Before the cast: ASCII counts are not limited by the count type.
                if (!(cnt <= double(rd.Remaining())))
                    rd.Fail("a list in element \"" + e.name +
                            "\" runs past the end of the file (truncated or corrupt)");
                size_t m = size_t(cnt);
                size_t minItem = fmt == Format::Ascii ? 2 : TypeSize(p.type);
                if (m > rd.Remaining() / minItem + 1)
                    rd.Fail("a list of " + std::to_string(m) +
                            " items runs past the end of the file (truncated or corrupt)");
                if (isF && int(j) == ifi) {
                    uint32_t idx[4];
                    bool ok = m == 3 || m == 4;
                    for (size_t q = 0; q < m; ++q) {
                        double v = rd.Read(p.type);
                        if (!ok) continue;
                        if (!(v >= 0 && v < double(nv))) {  // also NaN; no cast of huge values
                            char text[32];
                            std::snprintf(text, sizeof text, "%.15g", v);
                            rd.Fail("face " + std::to_string(k) + ": vertex index " + text +
                                    " out of range (the PLY has " + std::to_string(nv) +
                                    " vertices)");
                        }
                        idx[q] = uint32_t(v);
                    }
                    if (!ok) {
                        ++mesh.skippedFaces;
                        continue;
                    }
                    mesh.indices.insert(mesh.indices.end(), {idx[0], idx[1], idx[2]});
                    if (m == 4) {
                        mesh.indices.insert(mesh.indices.end(), {idx[0], idx[2], idx[3]});
                        ++mesh.quadCount;
                    }
                } else {
                    for (size_t q = 0; q < m; ++q) rd.Read(p.type);
                }
            }
            if (isV) {
                Vec3f pt{float(vals[size_t(ix)]), float(vals[size_t(iy)]), float(vals[size_t(iz)])};
                if (!IsFinite(pt))
                    rd.Fail("vertex " + std::to_string(k) + " has a non-finite coordinate");
                mesh.p[size_t(k)] = pt;
                if (hasN) {
                    Vec3f nn{float(vals[size_t(inx)]), float(vals[size_t(iny)]), float(vals[size_t(inz)])};
                    if (!IsFinite(nn))
                        rd.Fail("vertex " + std::to_string(k) + " has a non-finite normal");
                    mesh.n[size_t(k)] = nn;
                }
                if (hasUV) {
                    mesh.uv[size_t(k)] = {float(vals[size_t(iu)]), float(vals[size_t(iv)])};
                    if (!std::isfinite(mesh.uv[size_t(k)][0]) || !std::isfinite(mesh.uv[size_t(k)][1]))
                        rd.Fail("vertex " + std::to_string(k) + " has a non-finite uv");
                }
            }
        }
    }
    return mesh;
}

std::string GunzipLimited(std::string_view data, size_t maxBytes, const std::string &filename) {
    auto fail = [&](const std::string &msg) { throw SceneError(FileLoc(filename, 0, 0), msg); };
    if (data.size() < 2 || uint8_t(data[0]) != 0x1f || uint8_t(data[1]) != 0x8b)
        fail("not a gzip file (no gzip header)");
    if (data.size() > size_t(std::numeric_limits<uInt>::max()))
        fail("compressed file too large");
    std::string out;
    z_stream zs;
    std::memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 16) != Z_OK) fail("zlib: cannot initialise");  // gzip wrapper
    zs.next_in = reinterpret_cast<Bytef *>(const_cast<char *>(data.data()));
    zs.avail_in = uInt(data.size());
    char buf[1 << 16];
    int rc = Z_OK;
    while (true) {
        zs.next_out = reinterpret_cast<Bytef *>(buf);
        zs.avail_out = sizeof buf;
        rc = inflate(&zs, Z_NO_FLUSH);
        size_t got = sizeof buf - zs.avail_out;
        if (out.size() + got > maxBytes) {
            inflateEnd(&zs);
            fail("decompressed PLY data exceed the limit of " + std::to_string(maxBytes) +
                 " bytes (PlyOptions::maxFileBytes); refusing");
        }
        out.append(buf, got);
        if (rc == Z_STREAM_END) {
            // Concatenated gzip members (as `cat a.gz b.gz`) continue the data.
            if (zs.avail_in > 0) {
                if (inflateReset(&zs) != Z_OK) break;
                continue;
            }
            break;
        }
        if (rc == Z_BUF_ERROR && zs.avail_in == 0) {
            inflateEnd(&zs);
            fail("truncated gzip data (unexpected end of file)");
        }
        if (rc != Z_OK) {
            std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
            inflateEnd(&zs);
            fail("corrupt gzip data (zlib: " + msg + ")");
        }
    }
    inflateEnd(&zs);
    return out;
}

PlyMesh ParsePlyGzip(std::string_view data, const std::string &filename, const PlyOptions &opts) {
    std::string why;
    if (!opts.IsValid(&why)) throw std::invalid_argument(why);
    std::string plain = GunzipLimited(data, opts.maxFileBytes, filename);
    return ParsePly(plain, filename, opts);
}

PlyMesh ReadPly(const std::string &path, const PlyOptions &opts) {
    std::string why;
    if (!opts.IsValid(&why)) throw std::invalid_argument(why);
    std::string data = ReadFileLimited(path, opts.maxFileBytes, "PLY file");
    if (path.size() >= 3 && path.compare(path.size() - 3, 3, ".gz") == 0)
        return ParsePlyGzip(data, path, opts);
    return ParsePly(data, path, opts);
}

}  // namespace dms::pbrt
