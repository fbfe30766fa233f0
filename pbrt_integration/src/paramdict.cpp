#include <dms_pbrt/paramdict.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dms::pbrt {
namespace {

const char *const kTypes[] = {"float",   "integer", "bool",    "string",  "rgb",
                              "spectrum", "blackbody", "point2", "vector2", "point3",
                              "vector3", "normal3", "texture"};

std::string Quote(const std::string &s) { return "\"" + s + "\""; }

std::string Describe(const ParsedParameter &p) { return Quote(p.type + " " + p.name); }

// Number of values of the kind a type stores.
size_t StoredCount(const ParsedParameter &p) {
    if (p.type == "integer") return p.ints.size();
    if (p.type == "bool") return p.bools.size();
    if (p.type == "string" || p.type == "texture") return p.strings.size();
    if (p.type == "spectrum") return p.strings.empty() ? p.floats.size() : p.strings.size();
    return p.floats.size();
}

std::vector<std::string> SplitValues(const std::string &text) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : text) {
        if (c == ' ' || c == '\t' || c == ',' || c == '\n') {
            if (!cur.empty()) out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
}

bool ParseIntText(const std::string &s, int *v) {
    const char *b = s.data(), *e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, *v);
    return r.ec == std::errc() && r.ptr == e && b != e;
}

bool ParseFloatText(const std::string &s, double *v) {
    const char *b = s.data(), *e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    if (b == e) return false;
    // from_chars accepts "nan"/"inf": require a digit or '.' after an optional sign.
    const char *d = (*b == '-') ? b + 1 : b;
    if (d == e || !((*d >= '0' && *d <= '9') || *d == '.')) return false;
    auto r = std::from_chars(b, e, *v);
    return r.ec == std::errc() && r.ptr == e && std::isfinite(*v);
}

bool ParseBoolText(const std::string &s, bool *v) {
    if (s == "true") { *v = true; return true; }
    if (s == "false") { *v = false; return true; }
    return false;
}

}  // namespace

bool IsValidParameterType(const std::string &type) {
    std::string t = CanonicalParameterType(type);
    for (const char *k : kTypes)
        if (t == k) return true;
    return false;
}

std::string CanonicalParameterType(const std::string &type) {
    if (type == "point") return "point3";
    if (type == "vector") return "vector3";
    if (type == "normal") return "normal3";
    return type;
}

std::string ParsedParameter::ToString() const {
    std::ostringstream os;
    os << Quote(type + " " + name) << " [";
    size_t n = 0;
    auto more = [&]() { return ++n <= 16; };
    for (double f : floats) { if (!more()) break; os << ' ' << f; }
    for (int i : ints) { if (!more()) break; os << ' ' << i; }
    for (const auto &s : strings) { if (!more()) break; os << ' ' << Quote(s); }
    for (uint8_t b : bools) { if (!more()) break; os << (b ? " true" : " false"); }
    if (ValueCount() > 16) os << " ... (" << ValueCount() << " values)";
    os << " ]";
    return os.str();
}

ParameterDictionary::ParameterDictionary(std::vector<ParsedParameter> params, FileLoc entityLoc)
    : params_(std::move(params)), entityLoc_(std::move(entityLoc)) {
    for (size_t i = 0; i < params_.size(); ++i)
        for (size_t j = 0; j < i; ++j)
            if (params_[i].name == params_[j].name)
                throw SceneError(params_[i].loc, "parameter " + Quote(params_[i].name) +
                                                     " given twice (first at " +
                                                     params_[j].loc.ToString() + ")");
}

const ParsedParameter *ParameterDictionary::Find(const std::string &name) const {
    for (const auto &p : params_)
        if (p.name == name) return &p;
    return nullptr;
}

const ParsedParameter *ParameterDictionary::FindTyped(const std::string &name,
                                                      const char *type) const {
    const ParsedParameter *p = Find(name);
    if (!p) return nullptr;
    p->lookedUp = true;  // looked up, even if it turns out to be invalid
    if (p->type != type)
        throw SceneError(p->loc, "parameter " + Quote(name) + " must be of type \"" + type +
                                     "\", not \"" + p->type + "\"");
    p->lookedUp = true;
    return p;
}

const ParsedParameter *ParameterDictionary::FindOne(const std::string &name, const char *type,
                                                    size_t count) const {
    const ParsedParameter *p = FindTyped(name, type);
    if (p && StoredCount(*p) != count)
        throw SceneError(p->loc, "parameter " + Describe(*p) + " expects " +
                                     std::to_string(count) + (count == 1 ? " value" : " values") +
                                     ", got " + std::to_string(StoredCount(*p)));
    return p;
}

float ParameterDictionary::GetOneFloat(const std::string &name, float def) const {
    const ParsedParameter *p = FindOne(name, "float", 1);
    return p ? float(p->floats[0]) : def;
}

int ParameterDictionary::GetOneInt(const std::string &name, int def) const {
    const ParsedParameter *p = FindOne(name, "integer", 1);
    return p ? p->ints[0] : def;
}

bool ParameterDictionary::GetOneBool(const std::string &name, bool def) const {
    const ParsedParameter *p = FindOne(name, "bool", 1);
    return p ? p->bools[0] != 0 : def;
}

std::string ParameterDictionary::GetOneString(const std::string &name,
                                              const std::string &def) const {
    const ParsedParameter *p = FindOne(name, "string", 1);
    return p ? p->strings[0] : def;
}

Vec3f ParameterDictionary::GetOnePoint3f(const std::string &name, Vec3f def) const {
    const ParsedParameter *p = FindOne(name, "point3", 3);
    return p ? Vec3f(float(p->floats[0]), float(p->floats[1]), float(p->floats[2])) : def;
}

Vec3f ParameterDictionary::GetOneVector3f(const std::string &name, Vec3f def) const {
    const ParsedParameter *p = FindOne(name, "vector3", 3);
    return p ? Vec3f(float(p->floats[0]), float(p->floats[1]), float(p->floats[2])) : def;
}

Vec3f ParameterDictionary::GetOneNormal3f(const std::string &name, Vec3f def) const {
    const ParsedParameter *p = FindOne(name, "normal3", 3);
    return p ? Vec3f(float(p->floats[0]), float(p->floats[1]), float(p->floats[2])) : def;
}

std::array<float, 2> ParameterDictionary::GetOnePoint2f(const std::string &name,
                                                        std::array<float, 2> def) const {
    const ParsedParameter *p = FindOne(name, "point2", 2);
    return p ? std::array<float, 2>{float(p->floats[0]), float(p->floats[1])} : def;
}

std::optional<RGB> ParameterDictionary::GetOptionalRGB(const std::string &name,
                                                       SpectrumType type) const {
    const ParsedParameter *p = Find(name);
    if (!p) return std::nullopt;
    p->lookedUp = true;
    RGB rgb;
    if (p->type == "rgb") {
        FindOne(name, "rgb", 3);
        rgb = RGB(float(p->floats[0]), float(p->floats[1]), float(p->floats[2]));
        if (type == SpectrumType::Illuminant || type == SpectrumType::Unbounded) {
            for (int c = 0; c < 3; ++c)
                if (rgb[c] < 0)
                    throw SceneError(p->loc, "parameter " + Describe(*p) +
                                                 " must not be negative");
        }
    } else if (p->type == "blackbody") {
        FindOne(name, "blackbody", 1);
        double t = p->floats[0];
        if (!(t > 0) || !std::isfinite(t))
            throw SceneError(p->loc, "parameter " + Describe(*p) +
                                         ": blackbody temperature must be positive (kelvin)");
        rgb = BlackbodyToRgb(t, type);
    } else if (p->type == "spectrum") {
        p->lookedUp = true;
        PiecewiseLinearSpectrum s;
        if (!p->strings.empty()) {
            if (p->strings.size() != 1)
                throw SceneError(p->loc, "parameter " + Describe(*p) +
                                             " expects one named spectrum");
            auto named = NamedSpectrum(p->strings[0]);
            if (!named) {
                std::string known;
                for (const auto &n : NamedSpectrumNames()) known += (known.empty() ? "" : ", ") + n;
                throw SceneError(p->loc, "parameter " + Describe(*p) + ": unknown named spectrum " +
                                             Quote(p->strings[0]) + " (known: " + known + ")");
            }
            s = *named;
        } else {
            std::string why;
            auto sp = PiecewiseLinearSpectrum::FromInterleaved(p->floats, &why);
            if (!sp) throw SceneError(p->loc, "parameter " + Describe(*p) + ": " + why);
            s = *sp;
            for (double v : s.value) {
                if (v < 0)
                    throw SceneError(p->loc, "parameter " + Describe(*p) +
                                                 ": spectrum values must not be negative");
                if (type == SpectrumType::Albedo && v > 1)
                    throw SceneError(p->loc, "parameter " + Describe(*p) +
                                                 ": reflectance spectrum values must be in [0, 1]");
            }
        }
        rgb = SpectrumToRgb(s, type);
        if (type == SpectrumType::Albedo)  // conversion may leave [0,1] slightly: clamp
            for (int c = 0; c < 3; ++c) rgb[c] = std::clamp(rgb[c], 0.f, 1.f);
    } else {
        throw SceneError(p->loc, "parameter " + Quote(name) +
                                     " must be a colour (\"rgb\", \"spectrum\" or \"blackbody\"), "
                                     "not \"" + p->type + "\"");
    }
    if (!IsFinite(rgb))
        throw SceneError(p->loc, "parameter " + Describe(*p) + " is not finite");
    if (type == SpectrumType::Albedo)
        for (int c = 0; c < 3; ++c)
            if (!(rgb[c] >= 0 && rgb[c] <= 1))
                throw SceneError(p->loc, "parameter " + Describe(*p) +
                                             ": reflectance values must be in [0, 1]");
    return rgb;
}

RGB ParameterDictionary::GetOneRGB(const std::string &name, RGB def, SpectrumType type) const {
    auto v = GetOptionalRGB(name, type);
    return v ? *v : def;
}

float ParameterDictionary::GetPositiveFloat(const std::string &name, float def) const {
    float v = GetOneFloat(name, def);
    if (Has(name) && !(v > 0 && std::isfinite(v)))
        throw SceneError(Loc(name), "parameter \"float " + name + "\" must be positive and finite");
    return v;
}

float ParameterDictionary::GetNonNegativeFloat(const std::string &name, float def) const {
    float v = GetOneFloat(name, def);
    if (Has(name) && !(v >= 0 && std::isfinite(v)))
        throw SceneError(Loc(name),
                         "parameter \"float " + name + "\" must be non-negative and finite");
    return v;
}

float ParameterDictionary::GetFloatInRange(const std::string &name, float def, float lo,
                                           float hi) const {
    float v = GetOneFloat(name, def);
    if (Has(name) && !(v >= lo && v <= hi)) {
        std::ostringstream os;
        os << "parameter \"float " << name << "\" must be in [" << lo << ", " << hi << "], got "
           << v;
        throw SceneError(Loc(name), os.str());
    }
    return v;
}

int ParameterDictionary::GetPositiveInt(const std::string &name, int def) const {
    int v = GetOneInt(name, def);
    if (Has(name) && !(v > 0))
        throw SceneError(Loc(name), "parameter \"integer " + name + "\" must be positive, got " +
                                        std::to_string(v));
    return v;
}

int ParameterDictionary::GetNonNegativeInt(const std::string &name, int def) const {
    int v = GetOneInt(name, def);
    if (Has(name) && !(v >= 0))
        throw SceneError(Loc(name), "parameter \"integer " + name +
                                        "\" must be non-negative, got " + std::to_string(v));
    return v;
}

int ParameterDictionary::GetIntInRange(const std::string &name, int def, int lo, int hi) const {
    int v = GetOneInt(name, def);
    if (Has(name) && !(v >= lo && v <= hi))
        throw SceneError(Loc(name), "parameter \"integer " + name + "\" must be in [" +
                                        std::to_string(lo) + ", " + std::to_string(hi) +
                                        "], got " + std::to_string(v));
    return v;
}

std::vector<float> ParameterDictionary::GetFloatArray(const std::string &name) const {
    const ParsedParameter *p = FindTyped(name, "float");
    if (!p) return {};
    return std::vector<float>(p->floats.begin(), p->floats.end());
}

std::vector<int> ParameterDictionary::GetIntArray(const std::string &name) const {
    const ParsedParameter *p = FindTyped(name, "integer");
    return p ? p->ints : std::vector<int>{};
}

std::vector<bool> ParameterDictionary::GetBoolArray(const std::string &name) const {
    const ParsedParameter *p = FindTyped(name, "bool");
    if (!p) return {};
    return std::vector<bool>(p->bools.begin(), p->bools.end());
}

std::vector<std::string> ParameterDictionary::GetStringArray(const std::string &name) const {
    const ParsedParameter *p = FindTyped(name, "string");
    return p ? p->strings : std::vector<std::string>{};
}

namespace {
std::vector<Vec3f> ToVec3(const ParsedParameter *p) {
    if (!p) return {};
    if (p->floats.size() % 3 != 0)
        throw SceneError(p->loc, "parameter " + Describe(*p) +
                                     ": number of values must be a multiple of 3, got " +
                                     std::to_string(p->floats.size()));
    std::vector<Vec3f> out(p->floats.size() / 3);
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = Vec3f(float(p->floats[3 * i]), float(p->floats[3 * i + 1]),
                       float(p->floats[3 * i + 2]));
    return out;
}
}  // namespace

std::vector<Vec3f> ParameterDictionary::GetPoint3fArray(const std::string &name) const {
    return ToVec3(FindTyped(name, "point3"));
}
std::vector<Vec3f> ParameterDictionary::GetVector3fArray(const std::string &name) const {
    return ToVec3(FindTyped(name, "vector3"));
}
std::vector<Vec3f> ParameterDictionary::GetNormal3fArray(const std::string &name) const {
    return ToVec3(FindTyped(name, "normal3"));
}

std::vector<std::array<float, 2>> ParameterDictionary::GetPoint2fArray(
    const std::string &name) const {
    const ParsedParameter *p = FindTyped(name, "point2");
    if (!p) return {};
    if (p->floats.size() % 2 != 0)
        throw SceneError(p->loc, "parameter " + Describe(*p) +
                                     ": number of values must be a multiple of 2, got " +
                                     std::to_string(p->floats.size()));
    std::vector<std::array<float, 2>> out(p->floats.size() / 2);
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = {float(p->floats[2 * i]), float(p->floats[2 * i + 1])};
    return out;
}

bool ParameterDictionary::Has(const std::string &name) const { return Find(name) != nullptr; }

std::string ParameterDictionary::TypeOf(const std::string &name) const {
    const ParsedParameter *p = Find(name);
    return p ? p->type : std::string();
}

FileLoc ParameterDictionary::Loc(const std::string &name) const {
    const ParsedParameter *p = Find(name);
    return p ? p->loc : entityLoc_;
}

void ParameterDictionary::MarkUsed(const std::string &name) const {
    if (const ParsedParameter *p = Find(name)) p->lookedUp = true;
}

std::string ParameterDictionary::GetTexture(const std::string &name) const {
    const ParsedParameter *p = FindOne(name, "texture", 1);
    return p ? p->strings[0] : std::string();
}

std::string ParameterDictionary::NoteNotUsed(const std::vector<std::string> &names,
                                             const std::string &context,
                                             const std::string &what) const {
    std::string list;
    for (const std::string &n : names) {
        const ParsedParameter *p = Find(n);
        if (!p) continue;
        p->lookedUp = true;
        list += (list.empty() ? "" : ", ") + Describe(*p);
    }
    if (list.empty()) return "";
    return entityLoc_.ToString() + ": note: " + (context.empty() ? "" : context + ": ") +
           (what.empty() ? std::string("not used by this renderer") : what) + ": " + list;
}

std::vector<std::string> ParameterDictionary::ReportUnused(bool permissive,
                                                           const std::string &context) const {
    std::vector<std::string> warnings;
    for (const auto &p : params_) {
        if (p.lookedUp) continue;
        std::string msg = "unknown parameter " + Describe(p);
        if (!context.empty()) msg += " for " + context;
        if (!permissive) throw SceneError(p.loc, msg);
        warnings.push_back(p.loc.ToString() + ": warning: " + msg + " (ignored)");
    }
    return warnings;
}

void ParameterDictionary::Override(const std::string &name, const std::string &valueText,
                                   const std::string &typeIfAbsent) {
    if (name.empty()) throw std::invalid_argument("--set: empty parameter name");
    std::vector<std::string> values = SplitValues(valueText);
    if (values.empty())
        throw std::invalid_argument("--set " + name + ": empty value");
    ParsedParameter np;
    np.name = name;
    np.loc = FileLoc("--set", 0, 0);
    ParsedParameter *existing = nullptr;
    for (auto &p : params_)
        if (p.name == name) existing = &p;
    std::string type;
    if (existing) {
        type = existing->type;
    } else if (!typeIfAbsent.empty()) {
        type = typeIfAbsent;
    } else {
        int iv;
        double fv;
        bool bv;
        if (ParseIntText(values[0], &iv)) type = "integer";
        else if (ParseFloatText(values[0], &fv)) type = "float";
        else if (ParseBoolText(values[0], &bv)) type = "bool";
        else type = "string";
        // A mix like "1 2.5" is a float list.
        if (type == "integer")
            for (const auto &v : values)
                if (!ParseIntText(v, &iv) && ParseFloatText(v, &fv)) type = "float";
    }
    np.type = type;
    auto bad = [&](const std::string &v) {
        return std::invalid_argument("--set " + name + "=" + valueText + ": \"" + v +
                                     "\" is not a valid " + type + " value");
    };
    if (type == "string") {
        // A single string keeps its spaces.
        np.strings.push_back(valueText);
    } else if (type == "integer") {
        for (const auto &v : values) {
            int iv;
            if (!ParseIntText(v, &iv)) throw bad(v);
            np.ints.push_back(iv);
        }
    } else if (type == "bool") {
        for (const auto &v : values) {
            bool bv;
            if (!ParseBoolText(v, &bv)) throw bad(v);
            np.bools.push_back(bv ? 1 : 0);
        }
    } else if (type == "spectrum" && values.size() == 1 && NamedSpectrum(values[0])) {
        np.strings.push_back(values[0]);
    } else {
        for (const auto &v : values) {
            double fv;
            if (!ParseFloatText(v, &fv)) throw bad(v);
            np.floats.push_back(fv);
        }
        size_t need = type == "rgb" ? 3 : (type == "blackbody" ? 1 : 0);
        if (type.rfind("point2", 0) == 0 || type == "vector2") need = 2;
        if (type == "point3" || type == "vector3" || type == "normal3") need = 3;
        if (need && np.floats.size() % need != 0)
            throw std::invalid_argument("--set " + name + "=" + valueText + ": a " + type +
                                        " value needs " + std::to_string(need) + " numbers");
    }
    if (existing) *existing = std::move(np);
    else params_.push_back(std::move(np));
}

std::string ParameterDictionary::ToString() const {
    std::string s;
    for (const auto &p : params_) s += p.ToString() + "\n";
    return s;
}

}  // namespace dms::pbrt
