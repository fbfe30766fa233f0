// dms_pbrt/paramdict.h: the parameter list of one scene entity ("type name" [values] ...).
//
// As in pbrt-v4, the parser stores every parameter with its declared type; the host's Create()
// functions read them with the typed getters below. A parameter found under the requested name
// but with the wrong type or number of values is a SceneError at the parameter's location.
// Reading a parameter marks it as used; after creating an entity the host calls ReportUnused()
// so that every parameter the renderer does not model is reported ("model only what a scene
// needs"; --permissive turns these errors into warnings).
//
// Types accepted in a scene (pbrt-v4 spelling): float, integer, bool, string, rgb, spectrum,
// blackbody, point2, vector2, point3, vector3, normal3 (also "point", "vector", "normal" for the
// 3D ones) and texture (the name of a Texture directive's texture: GetTexture()).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <dms/geometry.h>
#include <dms/spectrum.h>
#include <dms_pbrt/color.h>
#include <dms_pbrt/file_loc.h>

namespace dms::pbrt {

/// One parameter as written in the scene. `type` is canonical: "point"/"vector"/"normal" are
/// stored as "point3"/"vector3"/"normal3".
struct ParsedParameter {
    std::string type;  ///< canonical pbrt type keyword
    std::string name;
    FileLoc loc;       ///< location of the "type name" string
    std::vector<double> floats;        ///< float, rgb, blackbody, point*/vector*/normal*, and
                                       ///< sampled spectra (lambda, value pairs)
    std::vector<int> ints;             ///< integer
    std::vector<std::string> strings;  ///< string; spectrum given by name
    std::vector<uint8_t> bools;        ///< bool (0/1)
    mutable bool lookedUp = false;     ///< set by every getter that reads it

    /// Number of values, whatever their kind.
    size_t ValueCount() const { return floats.size() + ints.size() + strings.size() + bools.size(); }
    /// `"type name" [ v0 v1 ... ]` (long lists are elided), for messages and debugging.
    std::string ToString() const;
};

/// True if `type` is a type keyword the scene format accepts (canonical or alias, not texture).
bool IsValidParameterType(const std::string &type);
/// "point" -> "point3", "vector" -> "vector3", "normal" -> "normal3"; others unchanged.
std::string CanonicalParameterType(const std::string &type);

class ParameterDictionary {
  public:
    ParameterDictionary() = default;
    /// `entityLoc` is where the entity's directive is (Loc() of an absent parameter).
    /// Throws SceneError if a name appears twice.
    ParameterDictionary(std::vector<ParsedParameter> params, FileLoc entityLoc);

    // ---- single values: return `def` when absent; throw SceneError on a wrong type/count ----
    float GetOneFloat(const std::string &name, float def) const;
    int GetOneInt(const std::string &name, int def) const;
    bool GetOneBool(const std::string &name, bool def) const;
    std::string GetOneString(const std::string &name, const std::string &def) const;
    Vec3f GetOnePoint3f(const std::string &name, Vec3f def) const;
    Vec3f GetOneVector3f(const std::string &name, Vec3f def) const;
    Vec3f GetOneNormal3f(const std::string &name, Vec3f def) const;
    std::array<float, 2> GetOnePoint2f(const std::string &name, std::array<float, 2> def) const;

    /// A colour in linear sRGB from an "rgb", "spectrum" (sampled pairs or a named spectrum) or
    /// "blackbody" parameter, converted as described in color.h for `type`:
    /// Albedo values must lie in [0, 1] (else SceneError); Illuminant spectra and blackbodies are
    /// normalised to luminance 1 (an rgb illuminant is passed through unchanged).
    RGB GetOneRGB(const std::string &name, RGB def, SpectrumType type) const;
    /// As GetOneRGB, but std::nullopt when absent.
    std::optional<RGB> GetOptionalRGB(const std::string &name, SpectrumType type) const;

    // ---- positive/ranged helpers: as GetOne*, but SceneError at the parameter's location for
    // NaN, Inf or a value outside the range. The default is not checked. ----
    float GetPositiveFloat(const std::string &name, float def) const;     ///< > 0, finite
    float GetNonNegativeFloat(const std::string &name, float def) const;  ///< >= 0, finite
    float GetFloatInRange(const std::string &name, float def, float lo, float hi) const;  ///< [lo, hi]
    int GetPositiveInt(const std::string &name, int def) const;     ///< > 0
    int GetNonNegativeInt(const std::string &name, int def) const;  ///< >= 0
    int GetIntInRange(const std::string &name, int def, int lo, int hi) const;  ///< [lo, hi]

    // ---- arrays: empty when absent; SceneError on a wrong type or a count that is not a
    // multiple of the tuple size ----
    std::vector<float> GetFloatArray(const std::string &name) const;
    std::vector<int> GetIntArray(const std::string &name) const;
    std::vector<bool> GetBoolArray(const std::string &name) const;
    std::vector<std::string> GetStringArray(const std::string &name) const;
    std::vector<Vec3f> GetPoint3fArray(const std::string &name) const;
    std::vector<Vec3f> GetVector3fArray(const std::string &name) const;
    std::vector<Vec3f> GetNormal3fArray(const std::string &name) const;
    std::vector<std::array<float, 2>> GetPoint2fArray(const std::string &name) const;

    // ---- introspection ----
    bool Has(const std::string &name) const;
    /// The parameter's declared (canonical) type, or "" if absent. Does not mark it used.
    std::string TypeOf(const std::string &name) const;
    /// Location of the parameter, or of the entity if absent.
    FileLoc Loc(const std::string &name) const;
    const FileLoc &EntityLoc() const { return entityLoc_; }
    const std::vector<ParsedParameter> &Parameters() const { return params_; }
    /// Marks a parameter as used without reading it (e.g. one the host deliberately ignores).
    void MarkUsed(const std::string &name) const;

    /// The texture name of a "texture name" parameter, or "" when absent. Throws SceneError at
    /// the parameter if it has another type or not exactly one name.
    std::string GetTexture(const std::string &name) const;

    /// Parameters the renderer knows (pbrt-v4 defines them) but does not use: marks every one of
    /// `names` that is present as used and returns ONE note naming them all,
    /// "file:line:col: note: <context>: <what>: \"type name\", ..." at the entity (`what`
    /// defaults to "not used by this renderer"), or "" if none is present.
    std::string NoteNotUsed(const std::vector<std::string> &names, const std::string &context,
                            const std::string &what = "") const;

    /// Parameters never read. permissive == false: throws SceneError at the first one,
    /// "unknown parameter \"type name\"" (+ " for <context>" if `context` is non-empty, e.g.
    /// "Camera \"perspective\""). permissive == true: returns one warning line per unused
    /// parameter, "file:line:col: warning: unknown parameter ... (ignored)", and throws nothing.
    std::vector<std::string> ReportUnused(bool permissive, const std::string &context = "") const;

    /// dms_render --set name=value. Replaces (or adds) parameter `name` with the value parsed
    /// from `valueText`: the type is the existing parameter's, or, if absent, inferred from the
    /// text (integer, then float, then bool "true"/"false", else string). Several values may be
    /// separated by spaces or commas (e.g. "rgb" "0.1,0.2,0.3"). The overridden parameter is
    /// unread again and located at FileLoc{"--set", 0, 0}. Throws std::invalid_argument for a
    /// value that does not parse as the type (or a non-finite number). `typeIfAbsent`, if not
    /// empty, is the type of a parameter that is absent (e.g. "float" for "--set delta=0").
    void Override(const std::string &name, const std::string &valueText,
                  const std::string &typeIfAbsent = "");

    /// All parameters, one per line (for debugging).
    std::string ToString() const;

  private:
    const ParsedParameter *Find(const std::string &name) const;
    const ParsedParameter *FindTyped(const std::string &name, const char *type) const;
    const ParsedParameter *FindOne(const std::string &name, const char *type, size_t count) const;

    std::vector<ParsedParameter> params_;
    FileLoc entityLoc_;
};

}  // namespace dms::pbrt
