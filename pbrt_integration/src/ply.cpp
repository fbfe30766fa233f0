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

SceneError Fail(const std::string &filename, int line, const std::string &msg) {
    return SceneError(FileLoc(filename, line, line > 0 ? 1 : 0), msg);
}

// ---- header ------------------------------------------------------------------------------

struct Header {
    Format fmt = Format::Ascii;
    std::vector<Element> elements;
    size_t dataStart = 0;  ///< byte offset of the first byte after "end_header\n"
    int lines = 0;         ///< header lines (the data starts on line lines + 1)
};

/// One "property ..." line (w[0] == "property").
Property ParseProperty(const std::vector<std::string_view> &w, const std::string &file, int line) {
    Property p;
    if (w.size() == 5 && w[1] == "list") {
        auto ct = ParseType(w[2]), it = ParseType(w[3]);
        if (!ct || !it) throw Fail(file, line, "unknown PLY property type");
        if (!IsIntegral(*ct)) throw Fail(file, line, "PLY list count type must be an integer type");
        p.isList = true;
        p.countType = *ct;
        p.type = *it;
        p.name = std::string(w[4]);
    } else if (w.size() == 3) {
        auto t = ParseType(w[1]);
        if (!t) throw Fail(file, line, "unknown PLY property type \"" + std::string(w[1]) + "\"");
        p.type = *t;
        p.name = std::string(w[2]);
    } else {
        throw Fail(file, line, "bad PLY property line");
    }
    return p;
}

/// One "element NAME COUNT" line.
Element ParseElement(const std::vector<std::string_view> &w, const std::string &file, int line) {
    if (w.size() != 3) throw Fail(file, line, "bad PLY element line");
    Element e;
    e.name = std::string(w[1]);
    e.line = line;
    auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
    if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size())
        throw Fail(file, line, "bad element count \"" + std::string(w[2]) + "\"");
    return e;
}

Header ParseHeader(std::string_view data, const std::string &file) {
    Header h;
    size_t pos = 0;
    int line = 0;
    bool haveFormat = false, ended = false;
    while (pos < data.size() && !ended) {
        size_t eol = data.find('\n', pos);
        if (eol == std::string_view::npos) eol = data.size();
        std::string_view ln = data.substr(pos, eol - pos);
        pos = std::min(eol + 1, data.size());
        ++line;
        if (ln.size() > 4096) throw Fail(file, line, "PLY header line too long (corrupt header?)");
        std::vector<std::string_view> w = SplitWords(ln);
        if (line == 1) {
            if (w.size() != 1 || w[0] != "ply")
                throw Fail(file, 1, "not a PLY file (missing \"ply\" magic)");
            continue;
        }
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
        if (w[0] == "format") {
            if (w.size() != 3 || w[2] != "1.0") throw Fail(file, line, "bad PLY format line");
            if (w[1] == "ascii") h.fmt = Format::Ascii;
            else if (w[1] == "binary_little_endian") h.fmt = Format::BinaryLE;
            else if (w[1] == "binary_big_endian") h.fmt = Format::BinaryBE;
            else throw Fail(file, line, "unknown PLY format \"" + std::string(w[1]) + "\"");
            haveFormat = true;
        } else if (w[0] == "element") {
            h.elements.push_back(ParseElement(w, file, line));
        } else if (w[0] == "property") {
            if (h.elements.empty()) throw Fail(file, line, "PLY property before any element");
            h.elements.back().props.push_back(ParseProperty(w, file, line));
        } else if (w[0] == "end_header") {
            ended = true;
        } else {
            throw Fail(file, line,
                       "unexpected PLY header line \"" + std::string(ln.substr(0, 40)) + "\"");
        }
    }
    if (!ended) throw Fail(file, 0, "truncated or corrupt PLY header (no end_header)");
    if (!haveFormat) throw Fail(file, 0, "PLY header has no format line");
    h.dataStart = pos;
    h.lines = line;
    return h;
}

// ---- what the mesh is made of ------------------------------------------------------------

/// The vertex and face elements and the indices of the properties the mesh needs.
struct Layout {
    const Element *vertex = nullptr, *face = nullptr;
    int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, u = -1, v = -1;
    int indices = -1;  ///< the face's vertex_indices list
    bool hasNormals = false, hasUV = false;
};

/// The first property of e (in the element's order) that has one of the names, or -1.
int FindProperty(const Element &e, std::initializer_list<const char *> names) {
    for (size_t i = 0; i < e.props.size(); ++i)
        for (const char *name : names)
            if (e.props[i].name == name) return int(i);
    return -1;
}

Layout FindLayout(const Header &h, const std::string &file, const PlyOptions &opts) {
    Layout l;
    for (const Element &e : h.elements) {
        if (e.name == "vertex") {
            if (l.vertex) throw Fail(file, e.line, "PLY has two \"vertex\" elements");
            l.vertex = &e;
        } else if (e.name == "face") {
            if (l.face) throw Fail(file, e.line, "PLY has two \"face\" elements");
            l.face = &e;
        }
    }
    if (!l.vertex) throw Fail(file, 0, "PLY has no \"vertex\" element");
    const Element &ve = *l.vertex;
    if (ve.count > opts.maxVertices)
        throw Fail(file, ve.line, "PLY declares " + std::to_string(ve.count) +
                                      " vertices, more than the limit of " +
                                      std::to_string(opts.maxVertices));
    if (l.face && l.face->count > opts.maxFaces)
        throw Fail(file, l.face->line, "PLY declares " + std::to_string(l.face->count) +
                                           " faces, more than the limit of " +
                                           std::to_string(opts.maxFaces));
    l.x = FindProperty(ve, {"x"});
    l.y = FindProperty(ve, {"y"});
    l.z = FindProperty(ve, {"z"});
    if (l.x < 0 || l.y < 0 || l.z < 0) throw Fail(file, ve.line, "PLY vertex element lacks x, y or z");
    l.nx = FindProperty(ve, {"nx"});
    l.ny = FindProperty(ve, {"ny"});
    l.nz = FindProperty(ve, {"nz"});
    l.hasNormals = l.nx >= 0 && l.ny >= 0 && l.nz >= 0;
    l.u = FindProperty(ve, {"u", "s", "texture_u"});
    l.v = FindProperty(ve, {"v", "t", "texture_v"});
    if (l.u < 0) l.u = FindProperty(ve, {"texture_s"});
    if (l.v < 0) l.v = FindProperty(ve, {"texture_t"});
    l.hasUV = l.u >= 0 && l.v >= 0;
    const int x = l.x;
    for (int i : {l.x, l.y, l.z, l.hasNormals ? l.nx : x, l.hasNormals ? l.ny : x,
                  l.hasNormals ? l.nz : x, l.hasUV ? l.u : x, l.hasUV ? l.v : x})
        if (ve.props[size_t(i)].isList)
            throw Fail(file, ve.line, "PLY vertex property \"" + ve.props[size_t(i)].name +
                                          "\" must not be a list");
    if (l.face) {
        l.indices = FindProperty(*l.face, {"vertex_indices", "vertex_index"});
        if (l.indices < 0 || !l.face->props[size_t(l.indices)].isList)
            throw Fail(file, l.face->line, "PLY face element lacks a \"vertex_indices\" list");
        if (!IsIntegral(l.face->props[size_t(l.indices)].type))
            throw Fail(file, l.face->line, "PLY vertex_indices must have an integer item type");
    }
    return l;
}

/// Refuses a header that declares more data than the file holds, before any allocation.
void CheckDataSize(const Header &h, size_t remaining, const std::string &file) {
    long double need = 0;
    for (const Element &e : h.elements) {
        size_t minBytes = 0;
        for (const Property &p : e.props) {
            if (h.fmt == Format::Ascii) minBytes += 2;
            else minBytes += p.isList ? TypeSize(p.countType) : TypeSize(p.type);
        }
        need += (long double)e.count * (long double)minBytes;
    }
    if (h.fmt == Format::Ascii) need -= 1;  // the last value needs no separator
    if (need > (long double)remaining)
        throw Fail(file, 0, "PLY header declares more data than the file holds (needs at least " +
                                std::to_string((unsigned long long)std::min<long double>(need, 1e19L)) +
                                " bytes after the header, file has " + std::to_string(remaining) +
                                "): truncated or corrupt");
}

// ---- data --------------------------------------------------------------------------------

/// Reads a list's length and checks it against what the file still holds.
size_t ReadListLength(DataReader &rd, const Property &p, const Element &e, Format fmt) {
    const double cnt = rd.Read(p.countType);
    if (cnt < 0) rd.Fail("negative list length in element \"" + e.name + "\"");
    // Before the cast: ASCII counts are not limited by the count type.
    if (!(cnt <= double(rd.Remaining())))
        rd.Fail("a list in element \"" + e.name +
                "\" runs past the end of the file (truncated or corrupt)");
    const size_t m = size_t(cnt);
    const size_t minItem = fmt == Format::Ascii ? 2 : TypeSize(p.type);
    if (m > rd.Remaining() / minItem + 1)
        rd.Fail("a list of " + std::to_string(m) +
                " items runs past the end of the file (truncated or corrupt)");
    return m;
}

/// Face k's vertex_indices list of m items: a triangle or a quad (two triangles) is appended,
/// any other polygon is read and skipped.
void ReadFace(DataReader &rd, const Property &p, size_t m, uint64_t k, size_t nv, PlyMesh *mesh) {
    uint32_t idx[4];
    const bool ok = m == 3 || m == 4;
    for (size_t q = 0; q < m; ++q) {
        const double v = rd.Read(p.type);
        if (!ok) continue;
        if (!(v >= 0 && v < double(nv))) {  // also NaN; no cast of huge values
            char text[32];
            std::snprintf(text, sizeof text, "%.15g", v);
            rd.Fail("face " + std::to_string(k) + ": vertex index " + text +
                    " out of range (the PLY has " + std::to_string(nv) + " vertices)");
        }
        idx[q] = uint32_t(v);
    }
    if (!ok) {
        ++mesh->skippedFaces;
        return;
    }
    mesh->indices.insert(mesh->indices.end(), {idx[0], idx[1], idx[2]});
    if (m == 4) {
        mesh->indices.insert(mesh->indices.end(), {idx[0], idx[2], idx[3]});
        ++mesh->quadCount;
    }
}

/// Vertex k from its element's property values.
void StoreVertex(DataReader &rd, const Layout &l, const std::vector<double> &vals, uint64_t k,
                 PlyMesh *mesh) {
    auto at = [&](int i) { return float(vals[size_t(i)]); };
    const Vec3f pt{at(l.x), at(l.y), at(l.z)};
    if (!IsFinite(pt)) rd.Fail("vertex " + std::to_string(k) + " has a non-finite coordinate");
    mesh->p[size_t(k)] = pt;
    if (l.hasNormals) {
        const Vec3f nn{at(l.nx), at(l.ny), at(l.nz)};
        if (!IsFinite(nn)) rd.Fail("vertex " + std::to_string(k) + " has a non-finite normal");
        mesh->n[size_t(k)] = nn;
    }
    if (l.hasUV) {
        mesh->uv[size_t(k)] = {at(l.u), at(l.v)};
        if (!std::isfinite(mesh->uv[size_t(k)][0]) || !std::isfinite(mesh->uv[size_t(k)][1]))
            rd.Fail("vertex " + std::to_string(k) + " has a non-finite uv");
    }
}

}  // namespace

PlyMesh ParsePly(std::string_view data, const std::string &filename, const PlyOptions &opts) {
    if (data.size() >= 2 && (unsigned char)data[0] == 0x1f && (unsigned char)data[1] == 0x8b)
        throw Fail(filename, 0, "gzip-compressed PLY is not supported (decompress it first)");
    if (data.empty()) throw Fail(filename, 0, "not a PLY file (empty file)");
    const Header h = ParseHeader(data, filename);
    const Layout l = FindLayout(h, filename, opts);
    const size_t remaining = data.size() - h.dataStart;
    CheckDataSize(h, remaining, filename);

    PlyMesh mesh;
    const size_t nv = size_t(l.vertex->count);
    mesh.p.resize(nv);
    if (l.hasNormals) mesh.n.resize(nv);
    if (l.hasUV) mesh.uv.resize(nv);
    DataReader rd(data, h.dataStart, h.fmt, filename, h.lines + 1);
    rd.SetLineStart(h.dataStart);
    std::vector<double> vals;
    for (const Element &e : h.elements) {
        const bool isV = &e == l.vertex, isF = &e == l.face;
        if (isF) {
            const Property &fp = e.props[size_t(l.indices)];
            const size_t perTri = TypeSize(fp.countType) + 3 * TypeSize(fp.type);
            const size_t maxTris = h.fmt == Format::Ascii ? remaining / 8 : remaining / perTri;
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
                const size_t m = ReadListLength(rd, p, e, h.fmt);
                if (isF && int(j) == l.indices) ReadFace(rd, p, m, k, nv, &mesh);
                else
                    for (size_t q = 0; q < m; ++q) rd.Read(p.type);
            }
            if (isV) StoreVertex(rd, l, vals, k, &mesh);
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
