// pbrt-v4 textures (see textures.h).
#include <dms_pbrt/textures.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <tuple>

#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/image.h>

namespace dms::pbrt {
namespace {

std::string Quote(const std::string &s) { return "\"" + s + "\""; }

/// pbrt-v4's "uv" mapping: (s, t) = (su u + du, sv v + dv).
struct UvMapping {
    float su = 1, sv = 1, du = 0, dv = 0;
    std::array<float, 2> Map(const TextureEvalContext &c) const {
        return {su * c.uv[0] + du, sv * c.uv[1] + dv};
    }
};

class ConstantTexture final : public Texture {
  public:
    explicit ConstantTexture(RGB v) : v_(v) {}
    RGB Evaluate(const TextureEvalContext &) const override { return v_; }
    std::string Describe() const override { return "constant"; }

  private:
    RGB v_;
};

class CheckerboardTexture final : public Texture {
  public:
    CheckerboardTexture(UvMapping map, TexturedValue tex1, TexturedValue tex2)
        : map_(map), tex1_(std::move(tex1)), tex2_(std::move(tex2)) {}
    RGB Evaluate(const TextureEvalContext &c) const override {
        std::array<float, 2> st = map_.Map(c);
        double parity = std::floor(double(st[0])) + std::floor(double(st[1]));
        bool even = std::fmod(std::fabs(parity), 2.0) < 0.5;
        return even ? tex1_.Evaluate(c) : tex2_.Evaluate(c);
    }
    std::string Describe() const override { return "checkerboard"; }

  private:
    UvMapping map_;
    TexturedValue tex1_, tex2_;
};

class ScaleTexture final : public Texture {
  public:
    ScaleTexture(TexturedValue tex, TexturedValue scale) : tex_(std::move(tex)), scale_(std::move(scale)) {}
    RGB Evaluate(const TextureEvalContext &c) const override {
        return tex_.Evaluate(c) * scale_.Evaluate(c).r;
    }
    std::string Describe() const override { return "scale"; }

  private:
    TexturedValue tex_, scale_;
};

class MixTexture final : public Texture {
  public:
    MixTexture(TexturedValue tex1, TexturedValue tex2, TexturedValue amount)
        : tex1_(std::move(tex1)), tex2_(std::move(tex2)), amount_(std::move(amount)) {}
    RGB Evaluate(const TextureEvalContext &c) const override {
        float a = amount_.Evaluate(c).r;
        RGB r(0.f);
        if (a != 1) r += tex1_.Evaluate(c) * (1 - a);
        if (a != 0) r += tex2_.Evaluate(c) * a;
        return r;
    }
    std::string Describe() const override { return "mix"; }

  private:
    TexturedValue tex1_, tex2_, amount_;
};

enum class Wrap { Repeat, Black, Clamp };
enum class LookupFilter { Point, Bilinear };

class ImageTexture final : public Texture {
  public:
    ImageTexture(UvMapping map, std::shared_ptr<const Image> img, LookupFilter filter, Wrap wrap,
                 float scale, bool invert, bool singleChannel, std::string file)
        : map_(map), img_(std::move(img)), filter_(filter), wrap_(wrap), scale_(scale),
          invert_(invert), single_(singleChannel), file_(std::move(file)) {}

    RGB Evaluate(const TextureEvalContext &c) const override {
        std::array<float, 2> st = map_.Map(c);
        float s = st[0], t = 1 - st[1];
        RGB v;
        const float x = s * float(img_->width) - 0.5f, y = t * float(img_->height) - 0.5f;
        if (filter_ == LookupFilter::Point) {
            v = Texel(int(std::lround(x)), int(std::lround(y)));
        } else {
            float fx0 = std::floor(x), fy0 = std::floor(y);
            float dx = x - fx0, dy = y - fy0;
            int x0 = int(fx0), y0 = int(fy0);
            v = Texel(x0, y0) * ((1 - dx) * (1 - dy)) + Texel(x0 + 1, y0) * (dx * (1 - dy)) +
                Texel(x0, y0 + 1) * ((1 - dx) * dy) + Texel(x0 + 1, y0 + 1) * (dx * dy);
        }
        v = v * scale_;
        if (invert_)
            for (int k = 0; k < 3; ++k) v[k] = 1 - v[k];
        for (int k = 0; k < 3; ++k) v[k] = std::max(v[k], 0.f);
        if (single_) v = RGB((v.r + v.g + v.b) / 3);
        return v;
    }
    std::string Describe() const override { return "imagemap " + Quote(file_); }

  private:
    RGB Texel(int x, int y) const {
        const int w = img_->width, h = img_->height;
        switch (wrap_) {
        case Wrap::Repeat:
            x = ((x % w) + w) % w;
            y = ((y % h) + h) % h;
            break;
        case Wrap::Clamp:
            x = std::clamp(x, 0, w - 1);
            y = std::clamp(y, 0, h - 1);
            break;
        case Wrap::Black:
            if (x < 0 || x >= w || y < 0 || y >= h) return RGB(0.f);
            break;
        }
        return img_->At(x, y);
    }

    UvMapping map_;
    std::shared_ptr<const Image> img_;
    LookupFilter filter_;
    Wrap wrap_;
    float scale_;
    bool invert_, single_;
    std::string file_;
};

/// Reads a texture parameter that is a constant of `constType` or a texture of `textures`.
TexturedValue GetParam(const ParameterDictionary &pd, const std::string &name, RGB def,
                       bool isFloat, SpectrumType type, const TextureSet &textures) {
    TexturedValue v;
    v.value = def;
    std::string ty = pd.TypeOf(name);
    if (ty.empty()) {
        pd.MarkUsed(name);
        return v;
    }
    if (ty == "texture") {
        std::string tex = pd.GetTexture(name);
        const auto &ns = isFloat ? textures.floatTextures : textures.spectrumTextures;
        auto it = ns.find(tex);
        if (it == ns.end()) {
            const auto &other = isFloat ? textures.spectrumTextures : textures.floatTextures;
            std::string hint = other.count(tex) ? std::string(" (there is a ") +
                                                      (isFloat ? "spectrum" : "float") +
                                                      " texture of that name)"
                                                : std::string();
            throw SceneError(pd.Loc(name), std::string("parameter \"texture ") + name + "\": " +
                                               (isFloat ? "float" : "spectrum") + " texture " +
                                               Quote(tex) + " is not defined" + hint +
                                               " (define it with Texture before use)");
        }
        v.texture = it->second;
        return v;
    }
    if (isFloat) {
        float f = pd.GetOneFloat(name, def.r);
        if (!std::isfinite(f)) throw SceneError(pd.Loc(name), "parameter " + Quote(name) + " must be finite");
        v.value = RGB(f);
    } else {
        v.value = pd.GetOneRGB(name, def, type);
    }
    return v;
}

UvMapping ReadMapping(const ParameterDictionary &pd, const std::string &ctx) {
    std::string m = pd.GetOneString("mapping", "uv");
    if (m != "uv") {
        if (m == "spherical" || m == "cylindrical" || m == "planar")
            throw SceneError(pd.Loc("mapping"), ctx + ": texture mapping " + Quote(m) +
                                                    " is not supported (only \"uv\")");
        throw SceneError(pd.Loc("mapping"), ctx + ": texture mapping " + Quote(m) +
                                                " unknown (pbrt-v4: \"uv\", \"spherical\", "
                                                "\"cylindrical\", \"planar\")");
    }
    UvMapping u;
    u.su = pd.GetOneFloat("uscale", 1.f);
    u.sv = pd.GetOneFloat("vscale", 1.f);
    u.du = pd.GetOneFloat("udelta", 0.f);
    u.dv = pd.GetOneFloat("vdelta", 0.f);
    for (const char *n : {"uscale", "vscale", "udelta", "vdelta"}) {
        float v = pd.GetOneFloat(n, 0.f);
        if (!std::isfinite(v)) throw SceneError(pd.Loc(n), ctx + ": \"" + std::string(n) + "\" must be finite");
    }
    return u;
}

struct ImageKey {
    std::string path;
    int encoding;
    float gamma;
    bool operator<(const ImageKey &o) const {
        return std::tie(path, encoding, gamma) < std::tie(o.path, o.encoding, o.gamma);
    }
};

class TextureBuilder {
  public:
    TextureBuilder(const SceneDescription &scene, bool permissive, std::vector<std::string> *diag)
        : scene_(scene), permissive_(permissive), diag_(diag) {}

    TextureSet Run() {
        for (const TextureSceneEntity &e : scene_.textures) {
            const std::string ctx = "Texture " + Quote(e.texName) + " (" + e.valueType + " " + Quote(e.name) + ")";
            TexturePtr t = Create(e, ctx);
            Note(e.parameters.NoteNotUsed({"maxanisotropy"}, ctx));
            for (const std::string &w : e.parameters.ReportUnused(permissive_, ctx)) Note(w);
            (e.valueType == "float" ? set_.floatTextures : set_.spectrumTextures)[e.texName] = t;
        }
        return std::move(set_);
    }

  private:
    void Note(const std::string &s) {
        if (!s.empty() && diag_) diag_->push_back(s);
    }

    TexturePtr Create(const TextureSceneEntity &e, const std::string &ctx) {
        const ParameterDictionary &pd = e.parameters;
        const bool isFloat = e.valueType == "float";
        // Constants inside textures are unbounded (materials clamp albedos to [0, 1], as pbrt-v4).
        auto param = [&](const char *n, float def) {
            return GetParam(pd, n, RGB(def), isFloat, SpectrumType::Unbounded, set_);
        };
        auto floatParam = [&](const char *n, float def) {
            return GetParam(pd, n, RGB(def), true, SpectrumType::Unbounded, set_);
        };
        const std::string &cls = e.name;
        if (cls == "constant") {
            TexturedValue v = param("value", 1.f);
            if (v.IsTextured()) return v.texture;
            return std::make_shared<ConstantTexture>(v.value);
        }
        if (cls == "checkerboard") {
            int dim = pd.GetOneInt("dimension", 2);
            if (dim == 3)
                throw SceneError(pd.Loc("dimension"), ctx + ": a 3D checkerboard is not supported (only \"dimension\" 2)");
            if (dim != 2)
                throw SceneError(pd.Loc("dimension"), ctx + ": \"dimension\" must be 2 or 3");
            UvMapping m = ReadMapping(pd, ctx);
            return std::make_shared<CheckerboardTexture>(m, param("tex1", 1.f), param("tex2", 0.f));
        }
        if (cls == "scale") return std::make_shared<ScaleTexture>(param("tex", 1.f), floatParam("scale", 1.f));
        if (cls == "mix")
            return std::make_shared<MixTexture>(param("tex1", 0.f), param("tex2", 1.f), floatParam("amount", 0.5f));
        if (cls == "imagemap") return CreateImage(e, ctx, isFloat);
        static const char *const known[] = {"bilerp", "directionmix", "dots", "fbm", "marble",
                                            "ptex", "windy", "wrinkled"};
        for (const char *k : known)
            if (cls == k)
                throw SceneError(e.loc, ctx + ": texture class " + Quote(cls) +
                                            " is not supported (supported: constant, checkerboard, "
                                            "scale, mix, imagemap)");
        throw SceneError(e.loc, ctx + ": unknown texture class " + Quote(cls) +
                                    " (supported: constant, checkerboard, scale, mix, imagemap)");
    }

    TexturePtr CreateImage(const TextureSceneEntity &e, const std::string &ctx, bool isFloat) {
        const ParameterDictionary &pd = e.parameters;
        UvMapping m = ReadMapping(pd, ctx);
        std::string filter = pd.GetOneString("filter", "bilinear");
        LookupFilter lf;
        if (filter == "point") lf = LookupFilter::Point;
        else if (filter == "bilinear") lf = LookupFilter::Bilinear;
        else if (filter == "trilinear" || filter == "ewa") {
            lf = LookupFilter::Bilinear;
            Note(e.loc.ToString() + ": note: " + ctx + ": \"filter\" " + Quote(filter) +
                 " is evaluated as \"bilinear\" on the full-resolution image (no ray differentials)");
        } else {
            throw SceneError(pd.Loc("filter"), ctx + ": filter " + Quote(filter) +
                                                   " unknown (\"point\", \"bilinear\", \"trilinear\", \"ewa\")");
        }
        std::string wrapName = pd.GetOneString("wrap", "repeat");
        Wrap wrap;
        if (wrapName == "repeat") wrap = Wrap::Repeat;
        else if (wrapName == "black") wrap = Wrap::Black;
        else if (wrapName == "clamp") wrap = Wrap::Clamp;
        else if (wrapName == "octahedralsphere")
            throw SceneError(pd.Loc("wrap"), ctx + ": wrap \"octahedralsphere\" is not supported");
        else
            throw SceneError(pd.Loc("wrap"), ctx + ": wrap mode " + Quote(wrapName) +
                                                 " unknown (\"repeat\", \"black\", \"clamp\")");
        float scale = pd.GetOneFloat("scale", 1.f);
        if (!std::isfinite(scale)) throw SceneError(pd.Loc("scale"), ctx + ": \"scale\" must be finite");
        bool invert = pd.GetOneBool("invert", false);
        std::string file = pd.GetOneString("filename", "");
        if (file.empty()) throw SceneError(pd.Has("filename") ? pd.Loc("filename") : e.loc, ctx + ": \"filename\" is required");
        std::filesystem::path path(file);
        if (path.is_relative()) path = std::filesystem::path(scene_.baseDirectory) / path;
        std::string ext = path.extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
        std::string encName = pd.GetOneString("encoding", ext == ".png" ? "sRGB" : "linear");
        std::optional<ColorEncoding> enc = ColorEncoding::Parse(encName);
        if (!enc)
            throw SceneError(pd.Loc("encoding"), ctx + ": encoding " + Quote(encName) +
                                                     " unknown (\"sRGB\", \"linear\", \"gamma <value>\")");
        ImageKey key{path.lexically_normal().string(), int(enc->kind), enc->gamma};
        auto it = images_.find(key);
        std::shared_ptr<const Image> img;
        if (it != images_.end()) {
            img = it->second;
        } else {
            try {
                img = std::make_shared<const Image>(ReadImage(key.path, *enc));
            } catch (const ImageError &err) {
                throw SceneError(pd.Loc("filename"), ctx + ": cannot read image " + Quote(err.File()) + ": " + err.Message());
            }
            if (img->Empty()) throw SceneError(pd.Loc("filename"), ctx + ": image " + Quote(key.path) + " is empty");
            if (CountNonFinite(*img) > 0)
                throw SceneError(pd.Loc("filename"), ctx + ": image " + Quote(key.path) + " has non-finite pixels");
            images_[key] = img;
        }
        // A float texture of an RGB image takes the average of the channels.
        return std::make_shared<ImageTexture>(m, img, lf, wrap, scale, invert, isFloat, key.path);
    }

    const SceneDescription &scene_;
    bool permissive_;
    std::vector<std::string> *diag_;
    TextureSet set_;
    std::map<ImageKey, std::shared_ptr<const Image>> images_;
};

}  // namespace

RGB MeanOverUv(const TexturedValue &v) {
    if (!v.IsTextured()) return v.value;
    const int n = 256;
    double sum[3] = {0, 0, 0};
    TextureEvalContext c;
    c.n = Vec3f(0, 0, 1);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            c.uv = {(float(i) + 0.5f) / float(n), (float(j) + 0.5f) / float(n)};
            RGB r = v.texture->Evaluate(c);
            for (int k = 0; k < 3; ++k) sum[k] += double(r[k]);
        }
    return RGB(float(sum[0] / (n * n)), float(sum[1] / (n * n)), float(sum[2] / (n * n)));
}

TextureSet CreateTextures(const SceneDescription &scene, bool permissive,
                          std::vector<std::string> *diagnostics) {
    return TextureBuilder(scene, permissive, diagnostics).Run();
}

TexturedValue GetSpectrumTextureParam(const ParameterDictionary &pd, const std::string &name,
                                      RGB def, SpectrumType type, const TextureSet &textures) {
    return GetParam(pd, name, def, false, type, textures);
}

TexturedValue GetFloatTextureParam(const ParameterDictionary &pd, const std::string &name,
                                   float def, const TextureSet &textures) {
    return GetParam(pd, name, RGB(def), true, SpectrumType::Unbounded, textures);
}

}  // namespace dms::pbrt
