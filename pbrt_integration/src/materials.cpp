// Materials from scene entities (see materials.h).
#include <dms_pbrt/materials.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile_io.h>
#include <dms_pbrt/beam_diffusion.h>
#include <dms_pbrt/file_loc.h>

namespace dms::pbrt {

namespace {

bool FiniteNonNegative(RGB c) { return IsFinite(c) && c.r >= 0 && c.g >= 0 && c.b >= 0; }


void AddNote(std::vector<std::string> *notes, const std::string &n) {
    if (notes && !n.empty()) notes->push_back(n);
}

// "float mfp" or a colour ("rgb", "spectrum") or a texture (its mean, noted).
RGB ReadMfp(const ParameterDictionary &pd, const TextureSet &textures, bool *textured) {
    std::string ty = pd.TypeOf("mfp");
    *textured = false;
    if (ty.empty()) return RGB(1.f);
    if (ty == "float") return RGB(pd.GetOneFloat("mfp", 1.f));
    TexturedValue v = GetSpectrumTextureParam(pd, "mfp", RGB(1.f), SpectrumType::Unbounded, textures);
    *textured = v.IsTextured();
    return MeanOverUv(v);
}

void CreateSubsurface(const SceneEntity &e, const std::string &baseDirectory, Material *m,
                      MaterialSet *set, const TextureSet &textures, std::vector<std::string> *notes,
                      const std::string &ctx) {
    const ParameterDictionary &pd = e.parameters;
    // Rough dielectric boundary: not modelled (smooth Fresnel mirror + diffusion), noted.
    bool rough = false;
    for (const char *r : {"roughness", "uroughness", "vroughness"}) {
        if (!pd.Has(r)) continue;
        TexturedValue v = GetFloatTextureParam(pd, r, 0.f, textures);
        if (v.IsTextured() || v.value.r != 0) rough = true;
        pd.MarkUsed(r);
    }
    for (const char *r : {"roughness", "uroughness", "vroughness"}) {
        float v = pd.TypeOf(r) == "float" ? pd.GetOneFloat(r, 0.f) : 0.f;
        if (!std::isfinite(v) || v < 0)
            throw SceneError(pd.Loc(r), "subsurface: \"" + std::string(r) + "\" must be >= 0 and finite");
    }
    pd.GetOneBool("remaproughness", true);
    if (rough) {
        std::string list;
        for (const auto &p : pd.Parameters())
            if (p.name == "roughness" || p.name == "uroughness" || p.name == "vroughness" || p.name == "remaproughness")
                list += (list.empty() ? "" : ", ") + std::string("\"") + p.type + " " + p.name + "\"";
        AddNote(notes, e.loc.ToString() + ": note: " + ctx + ": not used by this renderer (the boundary is rendered smooth): " + list);
    }
    SubsurfaceParameters sp;
    sp.eta = pd.GetOneFloat("eta", 1.33f);
    if (!std::isfinite(sp.eta) || !(sp.eta > 0))
        throw SceneError(pd.Loc("eta"), "subsurface: \"eta\" must be positive and finite");
    sp.scale = pd.GetOneFloat("scale", 1.f);
    if (!std::isfinite(sp.scale) || !(sp.scale > 0))
        throw SceneError(pd.Loc("scale"), "subsurface: \"scale\" must be positive and finite");
    std::string profile = pd.GetOneString("profile", "better-dipole");
    if (profile == "better-dipole") sp.model = ProfileModel::BetterDipole;
    else if (profile == "dipole") sp.model = ProfileModel::Dipole;
    else sp.profileFile = profile;

    sp.mediumName = pd.GetOneString("name", "");
    float g = pd.GetOneFloat("g", 0.f);
    if (!(g > -1 && g < 1)) throw SceneError(pd.Loc("g"), "subsurface: \"g\" must be in (-1, 1)");
    MediumCoefficientsDouble c;
    std::optional<ScatteringCoefficients> unreduced;  // sigma_a/sigma_s/g and reflectance forms
    try {
        if (!sp.mediumName.empty()) {
            if (pd.Has("sigma_a") || pd.Has("sigma_s") || pd.Has("reflectance"))
                throw SceneError(pd.Loc("name"), "subsurface: give either \"name\", \"reflectance\" or \"sigma_a\"/\"sigma_s\"");
            if (g != 0)
                AddNote(notes, pd.Loc("g").ToString() + ": note: " + ctx +
                                   ": \"g\" is not used with \"name\" (the measured values are reduced coefficients; pbrt-v4 ignores it too)");
            g = 0;
            std::optional<MeasuredMedium> mm = FindMeasuredMedium(sp.mediumName);
            if (!mm) throw SceneError(pd.Loc("name"), "subsurface: unknown measured medium \"" + sp.mediumName + "\"");
            c = ScaleCoefficientsDouble(*mm, sp.scale);
        } else if (pd.Has("sigma_a") || pd.Has("sigma_s") || !pd.Has("reflectance")) {
            if (pd.Has("reflectance"))
                throw SceneError(pd.Loc("reflectance"), "subsurface: give either \"reflectance\" or \"sigma_a\"/\"sigma_s\"");
            if (pd.Has("sigma_a") != pd.Has("sigma_s"))
                throw SceneError(pd.Has("sigma_a") ? pd.Loc("sigma_a") : pd.Loc("sigma_s"),
                                 "subsurface: \"sigma_a\" and \"sigma_s\" must be given together");
            if (pd.Has("mfp")) throw SceneError(pd.Loc("mfp"), "subsurface: \"mfp\" needs \"reflectance\"");
            RGB sa = pd.GetOneRGB("sigma_a", RGB(.0011f, .0024f, .014f), SpectrumType::Unbounded);
            RGB ss = pd.GetOneRGB("sigma_s", RGB(2.55f, 3.21f, 3.77f), SpectrumType::Unbounded);
            if (!FiniteNonNegative(sa)) throw SceneError(pd.Loc("sigma_a"), "subsurface: \"sigma_a\" must be finite and >= 0");
            if (!FiniteNonNegative(ss)) throw SceneError(pd.Loc("sigma_s"), "subsurface: \"sigma_s\" must be finite and >= 0");
            for (int k = 0; k < 3; ++k) {
                c.sigma_a[k] = double(sa[k]) * sp.scale;
                c.sigma_s_prime[k] = double(ss[k]) * (1.0 - g) * sp.scale;
            }
            unreduced = ScatteringCoefficients{sa * sp.scale, ss * sp.scale, g};
        } else {
            TexturedValue refl = GetSpectrumTextureParam(pd, "reflectance", RGB(1.f), SpectrumType::Albedo, textures);
            bool mfpTextured = false;
            RGB mfp = ReadMfp(pd, textures, &mfpTextured);
            if (!FiniteNonNegative(mfp) || !(mfp.r > 0 && mfp.g > 0 && mfp.b > 0))
                throw SceneError(pd.Loc("mfp"), "subsurface: \"mfp\" must be positive and finite");
            RGB r = MeanOverUv(refl);
            for (int k = 0; k < 3; ++k) r[k] = std::clamp(r[k], 0.f, 1.f);
            if (refl.IsTextured()) {
                m->reflectanceTexture = refl.texture;
                m->reflectance = r;
                sp.texturedReflectance = true;
                if (!sp.profileFile.empty()) {
                    char buf[160];
                    std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", double(r.r), double(r.g), double(r.b));
                    AddNote(notes, pd.Loc("reflectance").ToString() + ": note: " + ctx +
                                       ": approximation: \"texture reflectance\" (" + refl.texture->Describe() +
                                       ") with a fitted \"profile\": the medium is homogeneous with its mean albedo " +
                                       buf + " over uv [0,1]^2");
                }
                // Otherwise the medium varies over the surface (MediumFromAlbedo at each camera
                // sample, HostScene::CameraMedium); this mean-albedo medium is the object's
                // (surface-sample spacing, light through the object).
            }
            if (mfpTextured)
                AddNote(notes, pd.Loc("mfp").ToString() + ": note: " + ctx +
                                   ": approximation: \"texture mfp\" is replaced by its mean over uv [0,1]^2");
            RGB scaledMfp = mfp * sp.scale;  // pbrt-v4 scales the mfp by "scale"
            SubsurfaceCoefficientsRgb cc =
                SubsurfaceFromDiffuse(GetBeamDiffusionAlbedoTable(g, sp.eta), r, scaledMfp);
            for (int k = 0; k < 3; ++k) {
                c.sigma_a[k] = cc.sigma_a[size_t(k)];
                c.sigma_s_prime[k] = cc.sigma_s[size_t(k)] * (1.0 - g);
            }
            unreduced = ScatteringCoefficients{
                RGB(float(cc.sigma_a[0]), float(cc.sigma_a[1]), float(cc.sigma_a[2])),
                RGB(float(cc.sigma_s[0]), float(cc.sigma_s[1]), float(cc.sigma_s[2])), g};
            sp.fromReflectance = true;
            sp.reflectance = r;
            sp.mfp = scaledMfp;
        }
        sp.g = g;
        c.eta = sp.eta;
        for (int k = 0; k < 3; ++k) {
            sp.sigma_a[k] = float(c.sigma_a[k]);
            sp.sigma_s_prime[k] = float(c.sigma_s_prime[k]);
        }
        DiffusionProfile prof = [&] {
            // Single scattering (DiffusionProfile::Scattering): the unreduced coefficients and g
            // where the material gives them; reduced ones with g = 0 otherwise (Create's default).
            if (sp.profileFile.empty()) {
                DiffusionProfile d = DiffusionProfile::Create(sp.model, c);
                return unreduced && unreduced->IsValid(nullptr) ? d.WithScattering(*unreduced) : d;
            }
            sp.model = ProfileModel::Fitted;
            std::filesystem::path path(sp.profileFile);
            if (path.is_relative() && !baseDirectory.empty()) path = std::filesystem::path(baseDirectory) / path;
            // The file's lengths are in its own unit (mm for the shipped profiles); "scale"
            // converts them to scene units exactly as it converts measured coefficients
            // (sigma_scene = sigma * scale, so lengths divide by scale). A fitted profile has no
            // single-scattering coefficients (its fit may contain that term already).
            return DiffusionProfile::FromFitted(
                ScaleFittedLengths(LoadFittedProfile(path.string()), sp.scale));
        }();
        m->medium = int(set->media.size());
        set->media.push_back(std::move(prof));
        set->mediumParameters.push_back(sp);
    } catch (const SceneError &) {
        throw;
    } catch (const std::exception &ex) {
        throw SceneError(pd.Has("profile") && !sp.profileFile.empty() ? pd.Loc("profile") : e.loc,
                         std::string("subsurface: ") + ex.what());
    }
}

}  // namespace

QuantizedAlbedo QuantizeAlbedo(RGB albedo) {
    QuantizedAlbedo q;
    for (int k = 0; k < 3; ++k) {
        const float a = std::clamp(albedo[k], 0.f, 1.f);  // NaN -> 0 below
        uint32_t level = 0;
        float v = 0;
        if (a >= 0x1p-11f) {
            const long step = std::lround(64.0 * std::log2(double(a)));  // in [-704, 0]
            level = uint32_t(std::max(step, -640L) + 641);                 // in [1, 641]
            v = float(std::exp2(double(int(level) - 641) / 64.0));
        }
        q.key |= level << (10 * k);
        q.albedo[k] = v;
    }
    return q;
}

bool HasSpatiallyVaryingMedium(const SubsurfaceParameters &sp) {
    return sp.fromReflectance && sp.texturedReflectance && sp.profileFile.empty();
}

DiffusionProfile MediumFromAlbedo(const SubsurfaceParameters &sp, RGB albedo) {
    RGB r;
    for (int k = 0; k < 3; ++k) r[k] = std::clamp(albedo[k], 0.f, 1.f);
    // As CreateSubsurface for a constant reflectance: sp.mfp is already scaled.
    SubsurfaceCoefficientsRgb cc = SubsurfaceFromDiffuse(GetBeamDiffusionAlbedoTable(sp.g, sp.eta), r, sp.mfp);
    MediumCoefficientsDouble c;
    for (int k = 0; k < 3; ++k) {
        c.sigma_a[k] = cc.sigma_a[size_t(k)];
        c.sigma_s_prime[k] = cc.sigma_s[size_t(k)] * (1.0 - sp.g);
    }
    c.eta = sp.eta;
    const ScatteringCoefficients unreduced{
        RGB(float(cc.sigma_a[0]), float(cc.sigma_a[1]), float(cc.sigma_a[2])),
        RGB(float(cc.sigma_s[0]), float(cc.sigma_s[1]), float(cc.sigma_s[2])), sp.g};
    DiffusionProfile d = DiffusionProfile::Create(sp.model, c);
    return unreduced.IsValid(nullptr) ? d.WithScattering(unreduced) : d;
}

FittedProfileParams ScaleFittedLengths(FittedProfileParams p, double scale) {
    const double lengthPower = p.model == FittedModel::GaussSum ? 2.0 : 1.0;  // variances: length^2
    const double factor = std::pow(scale, lengthPower);
    for (FittedChannel &c : p.channels)
        for (double &s : c.scales) s /= factor;
    p.meanFreePath = p.meanFreePath / float(scale);
    return p;
}

Material CreateMaterial(const std::string &type, const SceneEntity &e,
                        const std::string &baseDirectory, MaterialSet *set,
                        const TextureSet &textures, std::vector<std::string> *notes,
                        const std::string &contextIn) {
    const std::string ctx = contextIn.empty() ? "Material \"" + type + "\"" : contextIn;
    Material m;
    m.type = type;
    m.loc = e.loc;
    const ParameterDictionary &pd = e.parameters;
    if (type == "diffuse") {
        m.kind = MaterialKind::Diffuse;
        TexturedValue r = GetSpectrumTextureParam(pd, "reflectance", RGB(0.5f), SpectrumType::Albedo, textures);
        m.reflectanceTexture = r.texture;
        m.reflectance = r.IsTextured() ? MeanOverUv(r) : r.value;
        for (int k = 0; k < 3; ++k) m.reflectance[k] = std::clamp(m.reflectance[k], 0.f, 1.f);
        if (!FiniteNonNegative(m.reflectance) || MaxComponent(m.reflectance) > 1)
            throw SceneError(pd.Loc("reflectance"), "diffuse: \"reflectance\" must be in [0, 1]");
    } else if (type == "subsurface") {
        m.kind = MaterialKind::Subsurface;
        m.reflectance = RGB(0.f);
        CreateSubsurface(e, baseDirectory, &m, set, textures, notes, ctx);
    } else if (type == "interface") {
        m.kind = MaterialKind::Interface;
        m.reflectance = RGB(0.f);
    } else if (type.empty()) {
        throw SceneError(e.loc, "material has no type");
    } else {
        throw SceneError(e.loc, "material \"" + type +
                                    "\" is not supported (diffuse, subsurface, interface)");
    }
    // Parameters every pbrt-v4 material accepts but this renderer does not model.
    for (const char *p : {"displacement", "normalmap"})
        if (pd.Has(p)) throw SceneError(pd.Loc(p), "material parameter \"" + std::string(p) + "\" is not supported");
    return m;
}

int MaterialSet::Resolve(const ShapeSceneEntity &shape) const {
    if (!shape.namedMaterial.empty()) {
        auto it = named.find(shape.namedMaterial);
        if (it == named.end())
            throw SceneError(shape.loc, "named material \"" + shape.namedMaterial + "\" is not defined");
        return it->second;
    }
    if (shape.materialIndex >= 0) {
        if (size_t(shape.materialIndex) >= materials.size())
            throw SceneError(shape.loc, "material index out of range");
        return shape.materialIndex;
    }
    return defaultMaterial;
}

MaterialSet CreateMaterials(const SceneDescription &scene, bool permissive,
                            std::vector<std::string> *warnings, const TextureSet &textures) {
    MaterialSet set;
    auto report = [&](const SceneEntity &e, const std::string &ctx) {
        std::vector<std::string> w = e.parameters.ReportUnused(permissive, ctx);
        if (warnings) warnings->insert(warnings->end(), w.begin(), w.end());
    };
    for (const SceneEntity &e : scene.materials) {
        set.materials.push_back(CreateMaterial(e.name, e, scene.baseDirectory, &set, textures,
                                               warnings, "Material \"" + e.name + "\""));
        report(e, "Material \"" + e.name + "\"");
    }
    for (const auto &[name, e] : scene.namedMaterials) {
        std::string type = e.parameters.GetOneString("type", "");
        if (type.empty()) throw SceneError(e.loc, "named material \"" + name + "\" has no \"type\"");
        set.named[name] = int(set.materials.size());
        set.materials.push_back(CreateMaterial(type, e, scene.baseDirectory, &set, textures,
                                               warnings, "MakeNamedMaterial \"" + name + "\""));
        report(e, "MakeNamedMaterial \"" + name + "\"");
    }
    set.defaultMaterial = int(set.materials.size());
    Material def;
    def.type = "diffuse";
    set.materials.push_back(def);
    return set;
}

}  // namespace dms::pbrt
