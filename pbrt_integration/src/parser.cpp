#include <dms_pbrt/parser.h>

#include <charconv>
#include <cstdio>
#include <cmath>
#include <functional>
#include <map>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>

#include <dms_pbrt/tokenizer.h>

namespace dms::pbrt {
namespace {

namespace fs = std::filesystem;

std::string Quote(std::string_view s) { return "\"" + std::string(s) + "\""; }

// "123 bytes", "4.5 MB", "12.3 GB".
std::string FormatBytes(double b) {
    const char *units[] = {"bytes", "KB", "MB", "GB", "TB"};
    int u = 0;
    while (b >= 1000 && u < 4) {
        b /= 1000;
        ++u;
    }
    char buf[64];
    std::snprintf(buf, sizeof(buf), u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
    return buf;
}

std::string CanonicalPath(const std::string &p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::path(p.empty() ? "." : p), ec);
    if (ec) return fs::path(p).lexically_normal().string();
    return c.string();
}

std::string Describe(const Token &t) {
    if (t.IsString()) return "string " + std::string(t.text.substr(0, 60));
    return Quote(t.text.substr(0, 60));
}

struct GraphicsState {
    Transform ctm;
    bool reverseOrientation = false;
    int materialIndex = 0;
    std::string namedMaterial;
    int areaLightIndex = -1;
};

enum class BlockKind { Attribute, Transform, Object };

struct BlockEntry {
    BlockKind kind;
    GraphicsState saved;
    FileLoc loc;
};

struct Source {
    std::unique_ptr<Tokenizer> tok;
    std::optional<Token> peeked;
    std::string canonical;
};

class SceneParser {
  public:
    SceneParser(const ParseOptions &opts, const std::string &mainFile) : opts_(opts) {
        std::string why;
        if (!opts.IsValid(&why)) throw std::invalid_argument(why);
        mainFile_ = mainFile;
        FileLoc none(mainFile, 0, 0);
        scene_.camera.name = "perspective";
        scene_.camera.loc = none;
        scene_.camera.parameters = ParameterDictionary({}, none);
        auto def = [&](SceneEntity &e, const char *name) {
            e.name = name;
            e.loc = none;
            e.parameters = ParameterDictionary({}, none);
        };
        def(scene_.film, "rgb");
        def(scene_.sampler, "zsobol");
        def(scene_.integrator, "dms");
        def(scene_.filter, "gaussian");
        SceneEntity diffuse;
        def(diffuse, "diffuse");  // pbrt-v4's default material: diffuse, reflectance 0.5
        scene_.materials.push_back(std::move(diffuse));
        fs::path dir = fs::path(mainFile).parent_path();
        scene_.baseDirectory = dir.empty() ? std::string(".") : dir.string();
    }

    SceneDescription Run(std::unique_ptr<Tokenizer> main) {
        Source s;
        s.canonical = CanonicalPath(main->Filename());
        s.tok = std::move(main);
        scene_.files.push_back(s.tok->Filename());
        sources_.push_back(std::move(s));
        while (!sources_.empty()) {
            std::optional<Token> t = Next();
            if (!t) {
                sources_.pop_back();
                continue;
            }
            Directive(*t);
        }
        Finish();
        return std::move(scene_);
    }

  private:
    // ---- tokens ----
    Tokenizer &Cur() { return *sources_.back().tok; }
    std::optional<Token> Next() {
        Source &s = sources_.back();
        if (s.peeked) {
            std::optional<Token> t = s.peeked;
            s.peeked.reset();
            return t;
        }
        return s.tok->Next();
    }
    const std::optional<Token> &Peek() {
        Source &s = sources_.back();
        if (!s.peeked) s.peeked = s.tok->Next();
        return s.peeked;
    }
    FileLoc Loc(const Token &t) { return Cur().Loc(t); }
    [[noreturn]] void Fail(const Token &t, const std::string &msg) { throw SceneError(Loc(t), msg); }

    Token Expect(const std::string &what, const std::string &directive) {
        std::optional<Token> t = Next();
        if (!t) throw SceneError(Cur().EndLoc(), directive + ": unexpected end of file, expected " + what);
        return *t;
    }
    double ReadNumber(const std::string &directive) {
        Token t = Expect("a number", directive);
        std::optional<double> v = t.IsWord() ? ParseNumber(t.text) : std::nullopt;
        if (!v) Fail(t, directive + ": expected a number, got " + Describe(t));
        return *v;
    }
    std::string ReadString(const std::string &directive) {
        Token t = Expect("a quoted string", directive);
        if (!t.IsString()) Fail(t, directive + ": expected a quoted string, got " + Describe(t));
        return DequoteString(t, Cur().Filename());
    }
    // n numbers, optionally enclosed in [ ].
    std::vector<double> ReadNumbers(size_t n, const std::string &directive) {
        std::vector<double> v;
        const std::optional<Token> &p = Peek();
        bool bracket = p && p->IsOpenBracket();
        if (bracket) Next();
        for (size_t i = 0; i < n; ++i) v.push_back(ReadNumber(directive));
        if (bracket) {
            Token t = Expect("']'", directive);
            if (!t.IsCloseBracket())
                Fail(t, directive + ": expected ']' after " + std::to_string(n) + " numbers, got " +
                            Describe(t));
        }
        return v;
    }

    // ---- parameter lists ----
    ParameterDictionary ReadParams(const FileLoc &entityLoc, const std::string &directive) {
        std::vector<ParsedParameter> params;
        while (true) {
            const std::optional<Token> &p = Peek();
            if (!p || !p->IsString()) break;
            Token header = *Next();
            ParsedParameter param;
            param.loc = Loc(header);
            std::string decl = DequoteString(header, Cur().Filename());
            std::vector<std::string> words;
            {
                std::string w;
                for (char c : decl) {
                    if (c == ' ' || c == '\t') {
                        if (!w.empty()) words.push_back(w);
                        w.clear();
                    } else {
                        w += c;
                    }
                }
                if (!w.empty()) words.push_back(w);
            }
            if (words.size() != 2)
                Fail(header, directive + ": expected a parameter \"type name\", got " + Quote(decl));
            if (!IsValidParameterType(words[0]))
                Fail(header, directive + ": unknown parameter type " + Quote(words[0]) + " in " +
                                 Quote(decl));
            param.type = CanonicalParameterType(words[0]);
            param.name = words[1];
            ReadValues(param, header, directive);
            params.push_back(std::move(param));
        }
        return ParameterDictionary(std::move(params), entityLoc);
    }

    void ReadValues(ParsedParameter &param, const Token &header, const std::string &directive) {
        const std::string what = directive + ": parameter " + Quote(param.type + " " + param.name);
        std::optional<Token> first = Next();
        if (!first) throw SceneError(Cur().EndLoc(), what + ": unexpected end of file, expected a value");
        bool list = first->IsOpenBracket();
        size_t count = 0;
        auto one = [&](const Token &t) {
            if (++count > opts_.maxParameterValues) {
                // Stored as int32 or double, then copied into the mesh: at least this much.
                double bytes = double(count) * (param.type == "integer" ? 4 : 8);
                Fail(header, what + " has more than " + std::to_string(opts_.maxParameterValues) +
                                 " values (it would need more than " + FormatBytes(bytes) +
                                 " of memory); refusing");
            }
            const std::string &ty = param.type;
            if (ty == "string" || ty == "texture") {
                if (!t.IsString()) Fail(t, what + ": expected a quoted string, got " + Describe(t));
                param.strings.push_back(DequoteString(t, Cur().Filename()));
            } else if (ty == "bool") {
                std::string v = t.IsString() ? DequoteString(t, Cur().Filename()) : std::string(t.text);
                if (v == "true") param.bools.push_back(1);
                else if (v == "false") param.bools.push_back(0);
                else Fail(t, what + ": expected true or false, got " + Describe(t));
            } else if (ty == "spectrum" && t.IsString()) {
                if (!param.floats.empty() || !param.strings.empty())
                    Fail(t, what + ": a spectrum is either (wavelength value) pairs or one name");
                param.strings.push_back(DequoteString(t, Cur().Filename()));
            } else {
                std::optional<double> v = t.IsWord() ? ParseNumber(t.text) : std::nullopt;
                if (!v) Fail(t, what + ": expected a number, got " + Describe(t));
                if (!param.strings.empty())
                    Fail(t, what + ": a spectrum is either (wavelength value) pairs or one name");
                if (ty == "integer") {
                    if (*v != std::floor(*v)) Fail(t, what + ": " + Describe(t) + " is not an integer");
                    if (*v < double(std::numeric_limits<int>::min()) ||
                        *v > double(std::numeric_limits<int>::max()))
                        Fail(t, what + ": " + Describe(t) + " is out of the integer range");
                    param.ints.push_back(int(*v));
                } else {
                    param.floats.push_back(*v);
                }
            }
        };
        if (!list) {
            if (first->IsCloseBracket() || (first->IsWord() && !ParseNumber(first->text) &&
                                            first->text != "true" && first->text != "false"))
                Fail(*first, what + ": expected a value, got " + Describe(*first));
            one(*first);
            return;
        }
        while (true) {
            std::optional<Token> t = Next();
            if (!t) throw SceneError(Loc(*first), what + ": '[' without matching ']'");
            if (t->IsCloseBracket()) break;
            if (t->IsOpenBracket()) Fail(*t, what + ": unexpected '[' inside a value list");
            one(*t);
        }
    }

    // ---- state checks ----
    void VerifyOptions(const Token &t) {
        if (inWorld_) Fail(t, std::string(t.text) + " is not allowed after WorldBegin");
    }
    void VerifyWorld(const Token &t) {
        if (!inWorld_) Fail(t, std::string(t.text) + " is not allowed before WorldBegin");
    }
    void Once(const Token &t) {
        std::string d(t.text);
        auto it = seen_.find(d);
        if (it != seen_.end())
            Fail(t, d + " given twice (first at " + it->second.ToString() + ")");
        seen_[d] = Loc(t);
    }
    void Warn(const std::string &line) {
        scene_.warnings.push_back(line);
        if (opts_.warning) opts_.warning(line);
    }
    void Apply(const Token &t, const std::function<Transform()> &make) {
        try {
            gs_.ctm = gs_.ctm * make();
        } catch (const std::invalid_argument &e) {
            Fail(t, std::string(t.text) + ": " + e.what());
        }
    }
    static Transform FromColumnMajor(const std::vector<double> &v) {
        double m[4][4];
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) m[j][i] = v[size_t(4 * i + j)];  // pbrt: transposed
        return Transform(m);
    }

    // ---- directives ----
    // One handler per directive, found in a table (Directives()) that also says where the
    // directive may appear and whether it may be given only once. A handler gets the directive's
    // token, its name and its location, and reads its arguments.
    enum class Where { Anywhere, Options, World };
    using Handler = void (SceneParser::*)(const Token &t, const std::string &d, const FileLoc &loc);
    struct DirectiveEntry {
        Where where = Where::Anywhere;
        bool once = false;
        Handler handler = nullptr;
    };

    void Directive(const Token &t) {
        if (!t.IsWord()) Fail(t, "expected a directive, got " + Describe(t));
        const std::string d(t.text);
        if (ParseNumber(t.text)) Fail(t, "unexpected number " + Quote(d) + " (expected a directive)");
        const auto &table = Directives();
        auto it = table.find(d);
        if (it == table.end()) Fail(t, "unknown directive " + Quote(d));
        const DirectiveEntry &e = it->second;
        if (e.where == Where::Options) VerifyOptions(t);
        if (e.where == Where::World) VerifyWorld(t);
        if (e.once) Once(t);
        (this->*e.handler)(t, d, Loc(t));
    }

    static const std::map<std::string, DirectiveEntry, std::less<>> &Directives() {
        using W = Where;
        static const std::map<std::string, DirectiveEntry, std::less<>> table = {
            {"Translate", {W::Anywhere, false, &SceneParser::DoTranslate}},
            {"Scale", {W::Anywhere, false, &SceneParser::DoScale}},
            {"Rotate", {W::Anywhere, false, &SceneParser::DoRotate}},
            {"LookAt", {W::Anywhere, false, &SceneParser::DoLookAt}},
            {"Transform", {W::Anywhere, false, &SceneParser::DoTransform}},
            {"ConcatTransform", {W::Anywhere, false, &SceneParser::DoTransform}},
            {"Identity", {W::Anywhere, false, &SceneParser::DoIdentity}},
            {"CoordinateSystem", {W::Anywhere, false, &SceneParser::DoCoordinateSystem}},
            {"CoordSysTransform", {W::Anywhere, false, &SceneParser::DoCoordSysTransform}},
            {"AttributeBegin", {W::World, false, &SceneParser::DoBlockBegin}},
            {"TransformBegin", {W::Anywhere, false, &SceneParser::DoBlockBegin}},
            {"AttributeEnd", {W::Anywhere, false, &SceneParser::DoBlockEnd}},
            {"TransformEnd", {W::Anywhere, false, &SceneParser::DoBlockEnd}},
            {"ReverseOrientation", {W::World, false, &SceneParser::DoReverseOrientation}},
            {"WorldBegin", {W::Anywhere, false, &SceneParser::DoWorldBegin}},
            {"Camera", {W::Options, true, &SceneParser::DoCamera}},
            {"Film", {W::Options, true, &SceneParser::DoOptionEntity}},
            {"Sampler", {W::Options, true, &SceneParser::DoOptionEntity}},
            {"Integrator", {W::Options, true, &SceneParser::DoOptionEntity}},
            {"PixelFilter", {W::Options, true, &SceneParser::DoOptionEntity}},
            {"ColorSpace", {W::Anywhere, false, &SceneParser::DoColorSpace}},
            {"Material", {W::World, false, &SceneParser::DoMaterial}},
            {"MakeNamedMaterial", {W::World, false, &SceneParser::DoMakeNamedMaterial}},
            {"NamedMaterial", {W::World, false, &SceneParser::DoNamedMaterial}},
            {"LightSource", {W::World, false, &SceneParser::DoLightSource}},
            {"AreaLightSource", {W::World, false, &SceneParser::DoAreaLightSource}},
            {"Shape", {W::World, false, &SceneParser::DoShapeDirective}},
            {"ObjectBegin", {W::World, false, &SceneParser::DoObjectBegin}},
            {"ObjectEnd", {W::World, false, &SceneParser::DoObjectEnd}},
            {"ObjectInstance", {W::World, false, &SceneParser::DoObjectInstance}},
            {"Include", {W::Anywhere, false, &SceneParser::DoIncludeDirective}},
            {"Import", {W::Anywhere, false, &SceneParser::DoIncludeDirective}},
            {"Texture", {W::World, false, &SceneParser::DoTextureDirective}},
            {"MakeNamedMedium", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"MediumInterface", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"Option", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"Attribute", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"Accelerator", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"TransformTimes", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"ActiveTransform", {W::Anywhere, false, &SceneParser::DoUnsupported}},
            {"CoordSys", {W::Anywhere, false, &SceneParser::DoUnsupported}},
        };
        return table;
    }

    // -- transforms --
    void DoTranslate(const Token &t, const std::string &d, const FileLoc &) {
        auto v = ReadNumbers(3, d);
        Apply(t, [&] { return Transform::Translate(Vec3f(float(v[0]), float(v[1]), float(v[2]))); });
    }
    void DoScale(const Token &t, const std::string &d, const FileLoc &) {
        auto v = ReadNumbers(3, d);
        Apply(t, [&] { return Transform::Scale(float(v[0]), float(v[1]), float(v[2])); });
    }
    void DoRotate(const Token &t, const std::string &d, const FileLoc &) {
        auto v = ReadNumbers(4, d);
        Apply(t, [&] { return Transform::Rotate(float(v[0]), Vec3f(float(v[1]), float(v[2]), float(v[3]))); });
    }
    void DoLookAt(const Token &t, const std::string &d, const FileLoc &) {
        auto v = ReadNumbers(9, d);
        Apply(t, [&] {
            return Transform::LookAt(Vec3f(float(v[0]), float(v[1]), float(v[2])),
                                     Vec3f(float(v[3]), float(v[4]), float(v[5])),
                                     Vec3f(float(v[6]), float(v[7]), float(v[8])));
        });
    }
    /// Transform (replaces the CTM) and ConcatTransform (multiplies it).
    void DoTransform(const Token &t, const std::string &d, const FileLoc &) {
        auto v = ReadNumbers(16, d);
        Transform m;
        try {
            m = FromColumnMajor(v);
        } catch (const std::invalid_argument &e) {
            Fail(t, d + ": " + e.what());
        }
        gs_.ctm = d == "Transform" ? m : gs_.ctm * m;
    }
    void DoIdentity(const Token &, const std::string &, const FileLoc &) { gs_.ctm = Transform(); }
    void DoCoordinateSystem(const Token &, const std::string &d, const FileLoc &) {
        namedCoordSys_[ReadString(d)] = gs_.ctm;
    }
    void DoCoordSysTransform(const Token &, const std::string &d, const FileLoc &) {
        auto [nt, name] = ReadNameToken(d);
        auto it = namedCoordSys_.find(name);
        if (it == namedCoordSys_.end()) Fail(nt, d + ": unknown coordinate system " + Quote(name));
        gs_.ctm = it->second;
    }

    // -- blocks --
    void DoBlockBegin(const Token &, const std::string &d, const FileLoc &loc) {
        blocks_.push_back({d == "AttributeBegin" ? BlockKind::Attribute : BlockKind::Transform, gs_, loc});
    }
    void DoBlockEnd(const Token &t, const std::string &d, const FileLoc &) {
        BlockKind want = d == "AttributeEnd" ? BlockKind::Attribute : BlockKind::Transform;
        const char *begin = d == "AttributeEnd" ? "AttributeBegin" : "TransformBegin";
        if (blocks_.empty()) Fail(t, d + " without matching " + begin);
        if (blocks_.back().kind != want)
            Fail(t, d + " does not match the " + KindName(blocks_.back().kind) + " at " +
                        blocks_.back().loc.ToString());
        if (want == BlockKind::Attribute) gs_ = blocks_.back().saved;
        else gs_.ctm = blocks_.back().saved.ctm;
        blocks_.pop_back();
    }
    void DoReverseOrientation(const Token &, const std::string &, const FileLoc &) {
        gs_.reverseOrientation = !gs_.reverseOrientation;
    }
    void DoWorldBegin(const Token &t, const std::string &, const FileLoc &loc) {
        if (inWorld_) Fail(t, "WorldBegin given twice (first at " + worldLoc_.ToString() + ")");
        if (!blocks_.empty())
            Fail(t, "WorldBegin inside the " + KindName(blocks_.back().kind) + " at " +
                        blocks_.back().loc.ToString());
        inWorld_ = true;
        worldLoc_ = loc;
        gs_.ctm = Transform();
        namedCoordSys_["world"] = Transform();
    }

    // -- options --
    void DoCamera(const Token &, const std::string &d, const FileLoc &loc) {
        std::string name = ReadString(d);
        scene_.camera.name = name;
        scene_.camera.loc = loc;
        scene_.camera.parameters = ReadParams(loc, d + " " + Quote(name));
        scene_.camera.cameraFromWorld = gs_.ctm;
        namedCoordSys_["camera"] = gs_.ctm.Inverse();
    }
    /// Film, Sampler, Integrator, PixelFilter.
    void DoOptionEntity(const Token &, const std::string &d, const FileLoc &loc) {
        SceneEntity &e = d == "Film" ? scene_.film
                         : d == "Sampler" ? scene_.sampler
                         : d == "Integrator" ? scene_.integrator : scene_.filter;
        ReadEntity(d, loc, &e);
    }
    void DoColorSpace(const Token &t, const std::string &d, const FileLoc &) {
        std::string cs = ReadString(d);
        if (cs != "srgb") Fail(t, "ColorSpace " + Quote(cs) + " is not supported (only \"srgb\")");
    }

    // -- materials and lights --
    void DoMaterial(const Token &, const std::string &d, const FileLoc &loc) {
        SceneEntity e;
        ReadEntity(d, loc, &e);
        scene_.materials.push_back(std::move(e));
        gs_.materialIndex = int(scene_.materials.size() - 1);
        gs_.namedMaterial.clear();
    }
    void DoMakeNamedMaterial(const Token &t, const std::string &d, const FileLoc &loc) {
        SceneEntity e;
        ReadEntity(d, loc, &e);
        if (e.parameters.TypeOf("type") != "string")
            Fail(t, d + " " + Quote(e.name) + ": \"string type\" is required");
        auto it = scene_.namedMaterials.find(e.name);
        if (it != scene_.namedMaterials.end())
            Fail(t, d + ": named material " + Quote(e.name) + " already defined at " +
                        it->second.loc.ToString());
        std::string key = e.name;
        scene_.namedMaterials.emplace(key, std::move(e));
    }
    void DoNamedMaterial(const Token &, const std::string &d, const FileLoc &) {
        auto [nt, name] = ReadNameToken(d);
        if (!scene_.namedMaterials.count(name))
            Fail(nt, d + ": unknown named material " + Quote(name) +
                         " (define it with MakeNamedMaterial first)");
        gs_.namedMaterial = name;
        gs_.materialIndex = -1;
    }
    void DoLightSource(const Token &t, const std::string &d, const FileLoc &loc) {
        if (currentObject_) Fail(t, "LightSource inside ObjectBegin is not supported");
        TransformedSceneEntity e;
        ReadEntity(d, loc, &e);
        e.renderFromObject = gs_.ctm;
        scene_.lights.push_back(std::move(e));
    }
    void DoAreaLightSource(const Token &, const std::string &d, const FileLoc &loc) {
        TransformedSceneEntity e;
        ReadEntity(d, loc, &e);
        e.renderFromObject = gs_.ctm;
        scene_.areaLights.push_back(std::move(e));
        gs_.areaLightIndex = int(scene_.areaLights.size() - 1);
    }

    // -- shapes, instances, files, textures --
    void DoShapeDirective(const Token &t, const std::string &, const FileLoc &) { DoShape(t); }
    void DoObjectBegin(const Token &t, const std::string &d, const FileLoc &loc) {
        auto [nt, name] = ReadNameToken(d);
        if (currentObject_)
            Fail(t, "ObjectBegin inside ObjectBegin " + Quote(currentObject_->name) + " (at " +
                        currentObject_->loc.ToString() + ")");
        auto it = scene_.instanceDefinitions.find(name);
        if (it != scene_.instanceDefinitions.end())
            Fail(nt, "object " + Quote(name) + " already defined at " + it->second.loc.ToString());
        blocks_.push_back({BlockKind::Object, gs_, loc});
        InstanceDefinition def;
        def.name = name;
        def.loc = loc;
        currentObject_ = &scene_.instanceDefinitions.emplace(name, std::move(def)).first->second;
    }
    void DoObjectEnd(const Token &t, const std::string &, const FileLoc &) {
        if (!currentObject_) Fail(t, "ObjectEnd without matching ObjectBegin");
        if (blocks_.empty()) Fail(t, "ObjectEnd without matching ObjectBegin");
        if (blocks_.back().kind != BlockKind::Object)
            Fail(t, "ObjectEnd does not match the " + KindName(blocks_.back().kind) + " at " +
                        blocks_.back().loc.ToString());
        gs_ = blocks_.back().saved;
        blocks_.pop_back();
        currentObject_ = nullptr;
    }
    void DoObjectInstance(const Token &t, const std::string &d, const FileLoc &loc) {
        if (currentObject_) Fail(t, "ObjectInstance inside ObjectBegin is not supported");
        InstanceUse use;
        use.name = ReadString(d);
        use.loc = loc;
        use.renderFromInstance = gs_.ctm;
        scene_.instanceUses.push_back(std::move(use));
    }
    void DoIncludeDirective(const Token &t, const std::string &, const FileLoc &) { DoInclude(t); }
    void DoTextureDirective(const Token &t, const std::string &, const FileLoc &) { DoTexture(t); }
    void DoUnsupported(const Token &t, const std::string &d, const FileLoc &) {
        Fail(t, d + " is not supported by this renderer" + RefusedHint(d));
    }

    /// The directive's quoted name argument: its token (for error locations) and its text.
    std::pair<Token, std::string> ReadNameToken(const std::string &d) {
        Token nt = Expect("a quoted string", d);
        if (!nt.IsString()) Fail(nt, d + ": expected a quoted string, got " + Describe(nt));
        return {nt, DequoteString(nt, Cur().Filename())};
    }
    /// name + parameter list of an entity directive (Material "x" ..., LightSource "y" ...).
    void ReadEntity(const std::string &d, const FileLoc &loc, SceneEntity *e) {
        e->name = ReadString(d);
        e->loc = loc;
        e->parameters = ReadParams(loc, d + " " + Quote(e->name));
    }

    static std::string RefusedHint(const std::string &d) {
        if (d == "MakeNamedMedium" || d == "MediumInterface")
            return " (participating media are not implemented; use Material \"subsurface\")";
        return "";
    }
    static std::string KindName(BlockKind k) {
        return k == BlockKind::Attribute ? "AttributeBegin"
               : k == BlockKind::Transform ? "TransformBegin" : "ObjectBegin";
    }

    void DoShape(const Token &t) {
        const FileLoc loc = Loc(t);
        std::string name = ReadString("Shape");
        ParameterDictionary params = ReadParams(loc, "Shape " + Quote(name));
        ShapeMeshResult r =
            CreateShapeMesh(name, params, loc, Cur().Filename(), opts_.shapes, &plyCache_);
        for (const auto &w : r.warnings) Warn(w);
        if (!r.fromCache) {
            scene_.degenerateTrianglesSkipped += r.degenerateSkipped;
            totalTriangles_ += r.mesh->TriangleCount();
            if (totalTriangles_ > opts_.maxTotalTriangles) {
                // Per triangle: 3 indices, about one vertex (position + normal) of 24 bytes.
                double bytes = double(totalTriangles_) * (12 + 24);
                Fail(t, "the scene's meshes have more than " +
                            std::to_string(opts_.maxTotalTriangles) + " triangles (" +
                            std::to_string(totalTriangles_) + " with this Shape; about " +
                            FormatBytes(bytes) + " of memory); refusing");
            }
        }
        for (const auto &w : params.ReportUnused(opts_.permissive, "Shape " + Quote(name))) Warn(w);
        ShapeSceneEntity s;
        s.name = name;
        s.loc = loc;
        s.mesh = r.mesh;
        s.renderFromObject = gs_.ctm;
        s.reverseOrientation = gs_.reverseOrientation;
        s.materialIndex = gs_.materialIndex;
        s.namedMaterial = gs_.namedMaterial;
        s.areaLightIndex = gs_.areaLightIndex;
        if (currentObject_) {
            if (s.areaLightIndex >= 0)
                Fail(t, "area lights inside ObjectBegin are not supported (AreaLightSource at " +
                            scene_.areaLights[size_t(s.areaLightIndex)].loc.ToString() + ")");
            currentObject_->shapes.push_back(std::move(s));
        } else {
            scene_.shapes.push_back(std::move(s));
        }
    }

    // Texture "name" "float"|"spectrum" "class" params (the class is checked by the host).
    void DoTexture(const Token &t) {
        const FileLoc loc = Loc(t);
        TextureSceneEntity e;
        e.texName = ReadString("Texture");
        Token typeTok = Expect("a quoted string", "Texture");
        if (!typeTok.IsString()) Fail(typeTok, "Texture: expected a quoted string, got " + Describe(typeTok));
        e.valueType = DequoteString(typeTok, Cur().Filename());
        if (e.valueType != "float" && e.valueType != "spectrum")
            Fail(typeTok, "Texture " + Quote(e.texName) + ": texture type " + Quote(e.valueType) +
                              " unknown (must be \"float\" or \"spectrum\")");
        e.name = ReadString("Texture");
        e.loc = loc;
        e.parameters = ReadParams(loc, "Texture " + Quote(e.texName));
        e.renderFromObject = gs_.ctm;
        for (const TextureSceneEntity &o : scene_.textures)
            if (o.texName == e.texName && o.valueType == e.valueType)
                Fail(t, "Texture " + Quote(e.texName) + " (" + e.valueType + ") already defined at " +
                            o.loc.ToString());
        scene_.textures.push_back(std::move(e));
    }

    void DoInclude(const Token &t) {
        const std::string d(t.text);
        Token nt = Expect("a quoted file name", d);
        if (!nt.IsString()) Fail(nt, d + ": expected a quoted file name, got " + Describe(nt));
        std::string rel = DequoteString(nt, Cur().Filename());
        if (rel.empty()) Fail(nt, d + ": empty file name");
        fs::path p(rel);
        std::string path = p.is_absolute()
                               ? p.lexically_normal().string()
                               : (fs::path(Cur().Filename()).parent_path() / p).lexically_normal().string();
        std::string canon = CanonicalPath(path);
        for (const Source &s : sources_)
            if (s.canonical == canon)
                Fail(nt, d + " cycle: " + Quote(path) + " is already being read (" +
                             IncludeChain() + ")");
        if (int(sources_.size()) >= opts_.maxIncludeDepth)
            Fail(nt, d + ": nesting deeper than " + std::to_string(opts_.maxIncludeDepth) + " files");
        std::unique_ptr<Tokenizer> tok;
        try {
            tok = Tokenizer::FromFile(path, opts_.maxFileBytes);
        } catch (const SceneError &e) {
            Fail(nt, d + " " + Quote(path) + ": " + e.Message());
        }
        // The remaining tokens of the including file stay in its tokenizer (and peek slot).
        Source s;
        s.tok = std::move(tok);
        s.canonical = canon;
        scene_.files.push_back(path);
        sources_.push_back(std::move(s));
    }

    std::string IncludeChain() const {
        std::string c;
        for (const Source &s : sources_) c += (c.empty() ? "" : " -> ") + s.tok->Filename();
        return c;
    }

    void Finish() {
        if (!blocks_.empty()) {
            const BlockEntry &b = blocks_.back();
            throw SceneError(b.loc, KindName(b.kind) + " without matching " +
                                        (b.kind == BlockKind::Attribute ? "AttributeEnd"
                                         : b.kind == BlockKind::Transform ? "TransformEnd"
                                                                           : "ObjectEnd"));
        }
        if (!inWorld_)
            throw SceneError(FileLoc(mainFile_, 0, 0), "the scene has no WorldBegin");
        for (const InstanceUse &u : scene_.instanceUses)
            if (!scene_.instanceDefinitions.count(u.name))
                throw SceneError(u.loc, "ObjectInstance of undefined object " + Quote(u.name));
    }

    const ParseOptions &opts_;
    std::string mainFile_;
    SceneDescription scene_;
    std::vector<Source> sources_;
    GraphicsState gs_;
    std::vector<BlockEntry> blocks_;
    std::map<std::string, Transform> namedCoordSys_;
    std::map<std::string, FileLoc> seen_;
    bool inWorld_ = false;
    FileLoc worldLoc_;
    InstanceDefinition *currentObject_ = nullptr;
    PlyMeshCache plyCache_;
    size_t totalTriangles_ = 0;
};

}  // namespace

SceneDescription ParseSceneFile(const std::string &path, const ParseOptions &opts) {
    std::string why;
    if (!opts.IsValid(&why)) throw std::invalid_argument(why);
    SceneParser parser(opts, path);
    return parser.Run(Tokenizer::FromFile(path, opts.maxFileBytes));
}

SceneDescription ParseSceneString(std::string_view text, const std::string &pseudoFilename,
                                  const ParseOptions &opts) {
    std::string why;
    if (!opts.IsValid(&why)) throw std::invalid_argument(why);
    if (text.size() > opts.maxFileBytes)
        throw SceneError(FileLoc(pseudoFilename, 0, 0), "scene text is larger than the limit");
    SceneParser parser(opts, pseudoFilename);
    return parser.Run(std::make_unique<Tokenizer>(std::string(text), pseudoFilename));
}

}  // namespace dms::pbrt
