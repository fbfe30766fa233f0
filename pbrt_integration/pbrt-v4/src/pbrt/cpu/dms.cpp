// pbrt is Copyright(c) 1998-2020 Matt Pharr, Wenzel Jakob, and Greg Humphreys.
// The pbrt source code is licensed under the Apache License, Version 2.0.
// SPDX: Apache-2.0
//
// Integrator "dms": see dms.h and libdms's pbrt_integration/pbrt-v4/README.md.

#include <pbrt/cpu/dms.h>

#include <pbrt/cameras.h>
#include <pbrt/film.h>
#include <pbrt/lights.h>
#include <pbrt/lightsamplers.h>
#include <pbrt/materials.h>
#include <pbrt/options.h>
#include <pbrt/paramdict.h>
#include <pbrt/shapes.h>
#include <pbrt/util/colorspace.h>
#include <pbrt/util/error.h>
#include <pbrt/util/file.h>
#include <pbrt/util/hash.h>
#include <pbrt/util/parallel.h>
#include <pbrt/util/print.h>
#include <pbrt/util/progressreporter.h>
#include <pbrt/util/rng.h>
#include <pbrt/util/sampling.h>
#include <pbrt/util/spectrum.h>
#include <pbrt/util/stats.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <unordered_map>

namespace pbrt {

STAT_COUNTER("Integrator/DMS camera samples", nDMSCameraSamples);
STAT_COUNTER("Integrator/DMS VPLs", nDMSVpls);
STAT_COUNTER("Integrator/DMS shadow rays", nDMSShadowRays);

namespace {

// The translucent shapes BasicScene::CreateAggregate() reported.
struct DMSShapeRecord {
    pstd::vector<Shape> shapes;
    Material material;
    const ParameterDictionary *materialParameters;
    FileLoc loc;
};
std::vector<DMSShapeRecord> &DMSShapes() {
    static std::vector<DMSShapeRecord> records;
    return records;
}

dmsbridge::Float3 F3(Point3f p) {
    return {float(p.x), float(p.y), float(p.z)};
}
dmsbridge::Float3 F3(Vector3f v) {
    return {float(v.x), float(v.y), float(v.z)};
}
dmsbridge::Float3 F3(Normal3f n) {
    return {float(n.x), float(n.y), float(n.z)};
}
Point3f P3(const dmsbridge::Float3 &f) {
    return Point3f(f.x, f.y, f.z);
}
Vector3f V3(const dmsbridge::Float3 &f) {
    return Vector3f(f.x, f.y, f.z);
}

// The RGB of a non-emissive spectrum (an optical coefficient or an albedo) in color space
// _cs_: its XYZ under the color space's illuminant, normalized to the illuminant's Y, then
// _cs_'s RGB. This inverts pbrt-v4's RGB -> RGBUnboundedSpectrum/RGBAlbedoSpectrum upsampling
// up to the error of its fit (RGBUnboundedSpectrum's reflectance part is fitted so that this
// projection returns the RGB it was made from).
RGB CoefficientSpectrumToRGB(Spectrum s, const RGBColorSpace &cs) {
    Float X = 0, Y = 0, Z = 0, Yw = 0;
    for (Float lambda = Lambda_min; lambda <= Lambda_max; lambda += 1) {
        Float illum = cs.illuminant(lambda);
        Float v = s(lambda) * illum;
        X += Spectra::X()(lambda) * v;
        Y += Spectra::Y()(lambda) * v;
        Z += Spectra::Z()(lambda) * v;
        Yw += Spectra::Y()(lambda) * illum;
    }
    return cs.ToRGB(XYZ(X / Yw, Y / Yw, Z / Yw));
}

// A SubsurfaceMaterial parameter in RGB: the RGB as given ("rgb"), a constant ("float",
// "blackbody" is not meaningful here) or a spectrum projected to RGB. Textures are not
// supported by the pbrt-v4 dms integrator yet.
RGB MaterialRGB(const ParameterDictionary &dict, const std::string &name, RGB def,
                SpectrumType type, const RGBColorSpace &cs, const FileLoc *loc) {
    for (const ParsedParameter *p : dict.GetParameterVector()) {
        if (p->name != name)
            continue;
        if (p->type == "rgb" && p->floats.size() == 3)
            return RGB(p->floats[0], p->floats[1], p->floats[2]);
        if (p->type == "float" && p->floats.size() == 1)
            return RGB(p->floats[0], p->floats[0], p->floats[0]);
        if (p->type == "texture")
            ErrorExit(&p->loc,
                      "\"%s\": textured subsurface parameters are not supported by "
                      "Integrator \"dms\" (give a constant \"rgb %s\")",
                      name, name);
        Spectrum s = dict.GetOneSpectrum(name, nullptr, type, Allocator());
        if (!s)
            ErrorExit(&p->loc, "\"%s\": unable to read the parameter's spectrum.", name);
        return CoefficientSpectrumToRGB(s, cs);
    }
    return def;
}

bool HasParameter(const ParameterDictionary &dict, const std::string &name) {
    for (const ParsedParameter *p : dict.GetParameterVector())
        if (p->name == name)
            return true;
    return false;
}

// libdms's medium of a SubsurfaceMaterial, mapped as libdms's own host maps it
// (pbrt_integration/src/materials.cpp): "name" -> the measured table (reduced coefficients,
// g = 0) times "scale"; "sigma_a"/"sigma_s" (pbrt-v4's defaults) -> those times "scale",
// reduced by (1 - g); "reflectance" + "mfp" -> pbrt-v4's own inversion (SubsurfaceFromDiffuse on
// the photon beam diffusion table, as SubsurfaceMaterial::GetBSSRDF), in RGB.
dmsbridge::Medium MediumFromParameters(const ParameterDictionary &dict,
                                       const RGBColorSpace &cs, const FileLoc *loc) {
    dmsbridge::Medium m;
    m.eta = dict.GetOneFloat("eta", 1.33f);
    m.scale = dict.GetOneFloat("scale", 1.f);
    m.g = dict.GetOneFloat("g", 0.f);
    m.name = dict.GetOneString("name", "");
    if (!m.name.empty()) {
        m.g = 0;  // the measured values are reduced coefficients; pbrt-v4 ignores g too
        return m;
    }
    RGB sa, ss;
    if (HasParameter(dict, "reflectance")) {
        RGB r = MaterialRGB(dict, "reflectance", RGB(1, 1, 1), SpectrumType::Albedo, cs, loc);
        RGB mfp = MaterialRGB(dict, "mfp", RGB(1, 1, 1), SpectrumType::Unbounded, cs, loc);
        BSSRDFTable table(100, 64, Allocator());
        ComputeBeamDiffusionBSSRDF(m.g, m.eta, &table);
        for (int c = 0; c < 3; ++c) {
            // One channel at a time through pbrt-v4's own (spectral) inversion.
            SampledSpectrum rs(Clamp(r[c], 0, 1)), mfree(std::max<Float>(0, m.scale * mfp[c]));
            SampledSpectrum sig_a, sig_s;
            SubsurfaceFromDiffuse(table, rs, mfree, &sig_a, &sig_s);
            sa[c] = sig_a[0];
            ss[c] = sig_s[0];
        }
    } else {
        sa = m.scale * MaterialRGB(dict, "sigma_a", RGB(.0011f, .0024f, .014f),
                                   SpectrumType::Unbounded, cs, loc);
        ss = m.scale * MaterialRGB(dict, "sigma_s", RGB(2.55f, 3.21f, 3.77f),
                                   SpectrumType::Unbounded, cs, loc);
    }
    for (int c = 0; c < 3; ++c) {
        m.sigma_a[c] = std::max<Float>(0, sa[c]);
        m.sigma_s[c] = std::max<Float>(0, ss[c]);
    }
    return m;
}

// A translucent shape as a triangle mesh, counter-clockwise seen from outside (the side
// pbrt-v4's surface normal points to). Triangles give their vertices through
// Triangle::Sample(): SampleUniformTriangle() maps u = (1,0), (0,1), (0,0) to the
// barycentrics of p0, p1, p2 exactly. A sphere is tessellated like libdms's host
// (64 x 128) through Sphere::Sample() and circumscribed (see below).
void AppendShape(Shape shape, std::vector<Point3f> *p, std::vector<uint32_t> *indices,
                 std::unordered_map<uint64_t, std::vector<uint32_t>> *weld, const FileLoc *loc) {
    auto vertex = [&](Point3f q) -> uint32_t {
        uint32_t bits[3];
        std::memcpy(&bits[0], &q.x, 4);
        std::memcpy(&bits[1], &q.y, 4);
        std::memcpy(&bits[2], &q.z, 4);
        uint64_t h = Hash(bits[0], bits[1], bits[2]);
        for (uint32_t i : (*weld)[h])
            if ((*p)[i] == q)
                return i;
        (*weld)[h].push_back(uint32_t(p->size()));
        p->push_back(q);
        return uint32_t(p->size() - 1);
    };
    auto triangle = [&](Point3f a, Point3f b, Point3f c, Vector3f outward) {
        if (Dot(Cross(b - a, c - a), outward) < 0)
            std::swap(b, c);
        uint32_t ia = vertex(a), ib = vertex(b), ic = vertex(c);
        if (ia == ib || ib == ic || ia == ic)
            return;  // degenerate
        indices->insert(indices->end(), {ia, ib, ic});
    };

    if (shape.Is<Triangle>()) {
        pstd::optional<ShapeSample> s0 = shape.Sample(Point2f(1, 0));
        pstd::optional<ShapeSample> s1 = shape.Sample(Point2f(0, 1));
        pstd::optional<ShapeSample> s2 = shape.Sample(Point2f(0, 0));
        if (!s0 || !s1 || !s2)
            return;
        triangle(s0->intr.p(), s1->intr.p(), s2->intr.p(), Vector3f(s0->intr.n));
    } else if (shape.Is<Sphere>()) {
        // Sphere::Sample(u) is z = 1 - 2 u[0], phi = 2 pi u[1] in object space (the full
        // sphere): rings of equal theta steps as libdms's host tessellates spheres.
        constexpr int rings = 64, segments = 128;
        // The mesh is circumscribed about the true sphere (vertices pushed out by 1/cos of
        // the largest half-diagonal angle of a cell) so that libdms's surface samples lie
        // outside pbrt-v4's exact sphere and their shadow rays do not hit it.
        Float halfDiagonal = std::sqrt(Sqr(Pi / rings) + Sqr(2 * Pi / segments)) / 2;
        Float push = 1 / std::cos(halfDiagonal);
        Point3f top = shape.Sample(Point2f(0, 0))->intr.p();
        Point3f bottom = shape.Sample(Point2f(1, 0))->intr.p();
        Point3f center = (top + bottom) / 2;
        std::vector<std::vector<Point3f>> grid(rings + 1, std::vector<Point3f>(segments));
        std::vector<std::vector<Vector3f>> normal(rings + 1,
                                                  std::vector<Vector3f>(segments));
        for (int i = 0; i <= rings; ++i)
            for (int j = 0; j < segments; ++j) {
                Float theta = Pi * i / rings;
                Point2f u((1 - std::cos(theta)) / 2, Float(j) / segments);
                if (i == 0)
                    u = Point2f(0, 0);
                if (i == rings)
                    u = Point2f(1, 0);
                pstd::optional<ShapeSample> ss = shape.Sample(u);
                grid[i][j] = center + push * (ss->intr.p() - center);
                normal[i][j] = Vector3f(ss->intr.n);
            }
        for (int i = 0; i < rings; ++i)
            for (int j = 0; j < segments; ++j) {
                int j1 = (j + 1) % segments;
                Vector3f out = normal[i][j] + normal[i + 1][j] + normal[i + 1][j1];
                if (i > 0)
                    triangle(grid[i][j], grid[i + 1][j], grid[i][j1],
                             normal[i][j] + normal[i + 1][j] + normal[i][j1]);
                if (i + 1 < rings)
                    triangle(grid[i][j1], grid[i + 1][j], grid[i + 1][j1], out);
            }
    } else
        ErrorExit(loc,
                  "Integrator \"dms\": translucent (subsurface) shapes must be triangle "
                  "meshes (\"trianglemesh\", \"plymesh\", \"loopsubdiv\") or full "
                  "\"sphere\"s.");
}

std::string FormatRGB(RGB c) {
    return StringPrintf("(%f, %f, %f)", c.r, c.g, c.b);
}

}  // namespace

bool IsDMSIntegratorName(const std::string &name) {
    return name == "dms" || name == "jb" || name == "arbree" || name == "reference";
}

void DMSRecordShapes(const pstd::vector<Shape> &shapes, Material material,
                     const ParameterDictionary *materialParameters, const FileLoc *loc) {
    if (!material || !material.HasSubsurfaceScattering() || !materialParameters)
        return;
    DMSShapes().push_back(DMSShapeRecord{shapes, material, materialParameters, *loc});
}

// DMSIntegrator Method Definitions
DMSIntegrator::DMSIntegrator(const std::string &method,
                             dmsbridge::Parameters dmsParameters, int envVpls,
                             bool envImportance, int areaVpls, int indirectVpls,
                             int vplDepth, Float vplClamp,
                             const RGBColorSpace *colorSpace, Camera camera,
                             Sampler sampler, Primitive aggregate,
                             std::vector<Light> lights,
                             std::unique_ptr<VolPathIntegrator> volPath)
    : ImageTileIntegrator(camera, sampler, aggregate, lights),
      method(method),
      dmsParameters(std::move(dmsParameters)),
      envVpls(envVpls),
      areaVpls(areaVpls),
      indirectVpls(indirectVpls),
      vplDepth(vplDepth),
      envImportance(envImportance),
      vplClamp(vplClamp),
      colorSpace(colorSpace),
      volPath(std::move(volPath)) {}

int DMSIntegrator::ObjectAt(Material material, Point3f p) const {
    // pbrt-v4's SurfaceInteraction knows its material but not its shape: the object is the
    // one of that material whose bounds contain p (the nearest box if none does).
    int best = -1;
    Float bestDistance = Infinity;
    for (size_t i = 0; i < objects.size(); ++i) {
        if (objects[i].material != material)
            continue;
        Float d = DistanceSquared(p, objects[i].bounds);
        if (d < bestDistance) {
            bestDistance = d;
            best = int(i);
        }
    }
    return best;
}

bool DMSIntegrator::TranslucentHit(const SurfaceInteraction &isect) const {
    return isect.material && isect.material.HasSubsurfaceScattering() &&
           ObjectAt(isect.material, isect.p()) >= 0;
}

void DMSIntegrator::BuildTranslucentObjects() {
    std::map<const ParameterDictionary *, uint32_t> mediumOf;
    for (const DMSShapeRecord &rec : DMSShapes()) {
        auto iter = mediumOf.find(rec.materialParameters);
        uint32_t medium;
        if (iter == mediumOf.end()) {
            medium = uint32_t(input.media.size());
            input.media.push_back(
                MediumFromParameters(*rec.materialParameters, *colorSpace, &rec.loc));
            mediumOf[rec.materialParameters] = medium;
        } else
            medium = iter->second;

        std::vector<Point3f> p;
        std::vector<uint32_t> indices;
        std::unordered_map<uint64_t, std::vector<uint32_t>> weld;
        for (Shape s : rec.shapes)
            AppendShape(s, &p, &indices, &weld, &rec.loc);
        if (indices.empty())
            continue;
        dmsbridge::Mesh mesh;
        Bounds3f bounds;
        for (Point3f q : p) {
            mesh.p.push_back(F3(q));
            bounds = Union(bounds, q);
        }
        mesh.indices = std::move(indices);
        mesh.medium = medium;
        input.meshes.push_back(std::move(mesh));
        objects.push_back(TranslucentObject{rec.material, bounds});
    }
    if (!Options->quiet)
        for (size_t i = 0; i < input.meshes.size(); ++i) {
            const dmsbridge::Medium &m = input.media[input.meshes[i].medium];
            Printf("dms: translucent object %d: %d triangles, medium %s\n", int(i),
                   int(input.meshes[i].indices.size() / 3),
                   m.name.empty()
                       ? StringPrintf("sigma_a %s sigma_s %s g %f eta %f",
                                      FormatRGB(RGB(m.sigma_a[0], m.sigma_a[1], m.sigma_a[2])),
                                      FormatRGB(RGB(m.sigma_s[0], m.sigma_s[1], m.sigma_s[2])),
                                      m.g, m.eta)
                       : StringPrintf("\"%s\" scale %f eta %f", m.name, m.scale, m.eta));
        }
}

RGB DMSIntegrator::SpectrumToRGB(
    const std::function<SampledSpectrum(SampledWavelengths &)> &f) const {
    // A radiometric quantity's RGB as pbrt-v4's RGBFilm with its default "cie1931" sensor
    // records it (XYZ matching functions, then the color space's RGB), estimated with 16
    // stratified sets of 4 wavelengths instead of one.
    constexpr int nSets = 16;
    RGB sum(0, 0, 0);
    for (int k = 0; k < nSets; ++k) {
        SampledWavelengths lambda = SampledWavelengths::SampleVisible((k + 0.5f) / nSets);
        SampledSpectrum s = f(lambda);
        sum += s.ToRGB(lambda, *colorSpace);
    }
    return sum / nSets;
}

void DMSIntegrator::GenerateVpls(Float sceneRadius) {
    // Light samples for libdms, from pbrt-v4's lights through Light::SampleLe() (area and
    // infinite lights, photons) and Light::SampleLi() (point and distant lights). Spectra are
    // converted to RGB with SpectrumToRGB().
    RNG rng(Hash(Options->seed, 0x646d73u));
    Bounds3f sceneBounds = aggregate.Bounds();
    Point3f sceneCenter;
    Float radius;
    sceneBounds.BoundingSphere(&sceneCenter, &radius);
    std::vector<dmsbridge::Vpl> &vpls = input.vpls;

    std::vector<Light> areaLights;
    for (Light light : lights) {
        switch (light.Type()) {
        case LightType::Area:
            areaLights.push_back(light);
            break;
        case LightType::DeltaPosition: {
            if (!light.Is<PointLight>()) {
                Warning("Integrator \"dms\": %s is not turned into VPLs: translucent "
                        "objects do not receive its light.",
                        light.ToString());
                break;
            }
            // Intensity from the incident radiance at a reference point: I = L r^2.
            Point3f pRef = sceneCenter + Vector3f(2 * radius + 1, 0, 0);
            LightSampleContext ctx{Point3fi(pRef), Normal3f(), Normal3f()};
            pstd::optional<LightLiSample> ls0 =
                light.SampleLi(ctx, Point2f(0.5f, 0.5f), SampledWavelengths::SampleVisible(0.5f));
            if (!ls0)
                break;
            Point3f pLight = ls0->pLight.p();
            Float r2 = DistanceSquared(pLight, pRef);
            RGB I = SpectrumToRGB([&](SampledWavelengths &lambda) {
                pstd::optional<LightLiSample> ls = light.SampleLi(ctx, Point2f(0.5f, 0.5f), lambda);
                return ls ? ls->L * r2 : SampledSpectrum(0.f);
            });
            dmsbridge::Vpl v;
            v.type = dmsbridge::VplType::Omni;
            v.p = F3(pLight);
            v.rgb[0] = I.r; v.rgb[1] = I.g; v.rgb[2] = I.b;
            vpls.push_back(v);
            break;
        }
        case LightType::DeltaDirection: {
            Point3f pRef = sceneCenter;
            LightSampleContext ctx{Point3fi(pRef), Normal3f(), Normal3f()};
            pstd::optional<LightLiSample> ls0 =
                light.SampleLi(ctx, Point2f(0.5f, 0.5f), SampledWavelengths::SampleVisible(0.5f));
            if (!ls0)
                break;
            RGB E = SpectrumToRGB([&](SampledWavelengths &lambda) {
                pstd::optional<LightLiSample> ls = light.SampleLi(ctx, Point2f(0.5f, 0.5f), lambda);
                return ls ? ls->L : SampledSpectrum(0.f);
            });
            dmsbridge::Vpl v;
            v.type = dmsbridge::VplType::Directional;
            v.p = F3(ls0->wi);
            v.rgb[0] = E.r; v.rgb[1] = E.g; v.rgb[2] = E.b;
            vpls.push_back(v);
            break;
        }
        case LightType::Infinite: {
            // envvpls directional VPLs: stratified uniform directions ("uniform") or
            // pbrt-v4's own importance sampling of the light ("importance").
            int n = envVpls;
            int nTheta = std::max(1, int(std::sqrt(Float(n) / 2))), nPhi = std::max(1, n / nTheta);
            n = nTheta * nPhi;
            for (int i = 0; i < n; ++i) {
                Point2f u(((i / nPhi) + rng.Uniform<Float>()) / nTheta,
                          ((i % nPhi) + rng.Uniform<Float>()) / nPhi);
                Vector3f wLight;
                RGB E;
                if (!envImportance) {
                    wLight = SampleUniformSphere(u);
                    Ray ray(sceneCenter, wLight);
                    E = SpectrumToRGB([&](SampledWavelengths &lambda) {
                        return light.Le(ray, lambda) * (4 * Pi / n);
                    });
                } else {
                    // pbrt-v4's own importance sampling of the light's directions, as its
                    // integrators sample it (Light::SampleLi, solid-angle density).
                    LightSampleContext ctx{Point3fi(sceneCenter), Normal3f(), Normal3f()};
                    SampledWavelengths lambda0 = SampledWavelengths::SampleVisible(0.5f);
                    pstd::optional<LightLiSample> ls = light.SampleLi(ctx, u, lambda0, false);
                    if (!ls || ls->pdf == 0)
                        continue;
                    wLight = ls->wi;
                    Float pdf = ls->pdf;
                    E = SpectrumToRGB([&](SampledWavelengths &lambda) {
                        pstd::optional<LightLiSample> s = light.SampleLi(ctx, u, lambda, false);
                        return s ? s->L / (pdf * n) : SampledSpectrum(0.f);
                    });
                }
                if (E.r <= 0 && E.g <= 0 && E.b <= 0)
                    continue;
                dmsbridge::Vpl v;
                v.type = dmsbridge::VplType::Directional;
                v.p = F3(Normalize(wLight));
                v.rgb[0] = E.r; v.rgb[1] = E.g; v.rgb[2] = E.b;
                vpls.push_back(v);
            }
            break;
        }
        }
    }

    // areavpls oriented VPLs over all area lights, lights chosen by power, stratified.
    if (!areaLights.empty() && areaVpls > 0) {
        PowerLightSampler areaSampler(areaLights, Allocator());
        for (int i = 0; i < areaVpls; ++i) {
            pstd::optional<SampledLight> sl = areaSampler.Sample((i + rng.Uniform<Float>()) / areaVpls);
            if (!sl)
                continue;
            Point2f u1(rng.Uniform<Float>(), rng.Uniform<Float>());
            Point2f u2(rng.Uniform<Float>(), rng.Uniform<Float>());
            SampledWavelengths lambda0 = SampledWavelengths::SampleVisible(0.5f);
            pstd::optional<LightLeSample> les = sl->light.SampleLe(u1, u2, lambda0, 0);
            if (!les || !les->intr || les->pdfPos == 0 || les->pdfDir == 0)
                continue;
            // A cosine lobe about the emitting side's normal; intensity along the normal
            // I_n = L(p, w) (cos/pi) / (pdfPos pdfDir p_light N) (for a one-sided diffuse
            // emitter pdfDir = cos/pi, so I_n = L A / N; two-sided: twice, on the sampled side).
            Normal3f n = FaceForward(les->intr->n, les->ray.d);
            Float cosTheta = AbsDot(les->ray.d, n);
            Float w = cosTheta * InvPi / (les->pdfPos * les->pdfDir * sl->p * areaVpls);
            RGB I = SpectrumToRGB([&](SampledWavelengths &lambda) {
                pstd::optional<LightLeSample> s = sl->light.SampleLe(u1, u2, lambda, 0);
                return s ? s->L * w : SampledSpectrum(0.f);
            });
            dmsbridge::Vpl v;
            v.type = dmsbridge::VplType::Oriented;
            v.p = F3(les->intr->p());
            v.n = F3(n);
            v.rgb[0] = I.r; v.rgb[1] = I.g; v.rgb[2] = I.b;
            vpls.push_back(v);
        }
    }

    // indirectvpls VPLs from photon paths: a photon leaves a light (chosen by power) through
    // Light::SampleLe(), and at every non-specular, non-translucent surface it reaches (at most
    // vpldepth bounces) leaves an oriented VPL of intensity beta f(n, wi) along the shading
    // normal, then continues by BSDF sampling with Russian roulette. Translucent surfaces end
    // photon paths (they cast opaque shadows for indirect light). The throughput is carried
    // for 16 sets of wavelengths at once (non-dispersive BSDFs give them the same direction).
    if (indirectVpls > 0 && vplDepth > 0 && !lights.empty()) {
        PowerLightSampler lightSampler(lights, Allocator());
        constexpr int nSets = 16;
        std::vector<dmsbridge::Vpl> indirect;
        std::vector<std::array<SampledSpectrum, nSets>> indirectSpectra;
        std::vector<std::array<SampledWavelengths, nSets>> indirectLambdas;
        int64_t paths = 0, maxPaths = 64 * int64_t(indirectVpls) + 100000;
        ScratchBuffer buf;
        IndependentSampler independentSampler(1, Options->seed);
        Sampler photonSampler(&independentSampler);
        while (int(indirect.size()) < indirectVpls && paths < maxPaths) {
            ++paths;
            photonSampler.StartPixelSample(Point2i(0, 0), int(paths));
            pstd::optional<SampledLight> sl = lightSampler.Sample(rng.Uniform<Float>());
            if (!sl)
                break;
            Point2f u1(rng.Uniform<Float>(), rng.Uniform<Float>());
            Point2f u2(rng.Uniform<Float>(), rng.Uniform<Float>());
            std::array<SampledWavelengths, nSets> lambda{
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f),
                SampledWavelengths::SampleVisible(0.5f), SampledWavelengths::SampleVisible(0.5f)};
            Float lu = rng.Uniform<Float>();
            for (int k = 0; k < nSets; ++k)
                lambda[k] = SampledWavelengths::SampleVisible((k + lu) / nSets);
            std::array<SampledSpectrum, nSets> beta;
            pstd::optional<LightLeSample> les0;
            bool ok = true;
            for (int k = 0; k < nSets && ok; ++k) {
                pstd::optional<LightLeSample> les = sl->light.SampleLe(u1, u2, lambda[k], 0);
                if (!les || les->pdfPos == 0 || les->pdfDir == 0) {
                    ok = false;
                    break;
                }
                beta[k] = les->L * les->AbsCosTheta(les->ray.d) /
                          (sl->p * les->pdfPos * les->pdfDir);
                if (k == 0)
                    les0 = les;
            }
            if (!ok || !les0)
                continue;
            RayDifferential ray(les0->ray);
            Float beta0 = 0;
            for (int k = 0; k < nSets; ++k)
                beta0 += beta[k].Average();
            if (beta0 <= 0)
                continue;
            for (int depth = 0; depth < vplDepth; ++depth) {
                pstd::optional<ShapeIntersection> si = Intersect(ray);
                if (!si)
                    break;
                SurfaceInteraction &isect = si->intr;
                if (!isect.material) {
                    isect.SkipIntersection(&ray, si->tHit);
                    --depth;
                    continue;
                }
                if (isect.material.HasSubsurfaceScattering())
                    break;
                std::array<BSDF, nSets> bsdf;
                for (int k = 0; k < nSets; ++k)
                    bsdf[k] = isect.GetBSDF(ray, lambda[k], camera, buf, photonSampler);
                if (!bsdf[0])
                    break;
                Vector3f wo = isect.wo;
                if (IsNonSpecular(bsdf[0].Flags())) {
                    Normal3f n = FaceForward(isect.shading.n, wo);
                    dmsbridge::Vpl v;
                    v.type = dmsbridge::VplType::Oriented;
                    v.p = F3(isect.p());
                    v.n = F3(n);
                    std::array<SampledSpectrum, nSets> I;
                    for (int k = 0; k < nSets; ++k)
                        I[k] = beta[k] * bsdf[k].f(Vector3f(n), wo, TransportMode::Radiance);
                    indirect.push_back(v);
                    indirectSpectra.push_back(I);
                    indirectLambdas.push_back(lambda);
                }
                // Continue the photon path.
                Float uc = photonSampler.Get1D();
                Point2f u = photonSampler.Get2D();
                pstd::optional<BSDFSample> bs0 =
                    bsdf[0].Sample_f(wo, uc, u, TransportMode::Importance);
                if (!bs0)
                    break;
                for (int k = 0; k < nSets; ++k) {
                    pstd::optional<BSDFSample> bs =
                        k == 0 ? bs0 : bsdf[k].Sample_f(wo, uc, u, TransportMode::Importance);
                    if (!bs || bs->pdf == 0 || Dot(bs->wi, bs0->wi) < 0.9999f)
                        beta[k] = SampledSpectrum(0.f);
                    else
                        beta[k] *= bs->f * AbsDot(bs->wi, isect.shading.n) / bs->pdf;
                }
                ray = isect.SpawnRay(ray, bsdf[0], bs0->wi, bs0->flags, bs0->eta);
                // Russian roulette relative to the photon's initial power.
                Float betaAvg = 0;
                for (int k = 0; k < nSets; ++k)
                    betaAvg += beta[k].Average();
                Float q = std::max<Float>(0, 1 - betaAvg / beta0);
                if (depth > 0 && q > 0) {
                    if (rng.Uniform<Float>() < q)
                        break;
                    for (int k = 0; k < nSets; ++k)
                        beta[k] /= 1 - q;
                }
                if (betaAvg <= 0)
                    break;
            }
            buf.Reset();
        }
        for (size_t i = 0; i < indirect.size(); ++i) {
            RGB I(0, 0, 0);
            for (int k = 0; k < nSets; ++k)
                I += indirectSpectra[i][k].ToRGB(indirectLambdas[i][k], *colorSpace);
            I /= Float(nSets) * Float(paths);
            indirect[i].rgb[0] = I.r; indirect[i].rgb[1] = I.g; indirect[i].rgb[2] = I.b;
            vpls.push_back(indirect[i]);
        }
        if (!Options->quiet)
            Printf("dms: %d indirect VPLs from %d photon paths\n", int(indirect.size()),
                   int(paths));
    }
    if (!Options->quiet) {
        // The VPLs' total power by kind: directional VPLs sum to the integral of L over the
        // sphere (irradiance units), the others to their radiant intensity.
        RGB sum[3];
        int count[3] = {0, 0, 0};
        for (const dmsbridge::Vpl &v : vpls) {
            int k = int(v.type);
            sum[k] += RGB(v.rgb[0], v.rgb[1], v.rgb[2]);
            ++count[k];
        }
        Printf("dms: VPLs: %d directional (sum %s), %d oriented (sum %s), %d omni (sum %s)\n",
               count[0], FormatRGB(sum[0]), count[1], FormatRGB(sum[1]), count[2],
               FormatRGB(sum[2]));
    }
    nDMSVpls += vpls.size();
    input.vplClampDistance = vplClamp * sceneRadius;
}

void DMSIntegrator::Occluded(const dmsbridge::ShadowRay *rays, uint8_t *occluded,
                             size_t n) const {
    for (size_t i = 0; i < n; ++i) {
        const dmsbridge::ShadowRay &r = rays[i];
        Vector3f d = V3(r.d);
        Ray ray(P3(r.o) + r.tMin * d, d);
        Float tMax = r.tMax - r.tMin;
        occluded[i] = (tMax > 0 && IntersectP(ray, std::isinf(tMax) ? Infinity : tMax)) ? 1 : 0;
    }
    nDMSShadowRays += n;
}

void DMSIntegrator::Exit(const dmsbridge::ExitRay *rays, dmsbridge::ExitHit *hits,
                         size_t n) const {
    for (size_t i = 0; i < n; ++i) {
        const dmsbridge::ExitRay &r = rays[i];
        hits[i] = dmsbridge::ExitHit();
        Vector3f d = V3(r.d);
        Ray ray(P3(r.o) + r.tMin * d, d);
        pstd::optional<ShapeIntersection> si = Intersect(ray);
        if (!si)
            continue;
        const SurfaceInteraction &isect = si->intr;
        hits[i].t = r.tMin + si->tHit;
        if (!isect.material || !isect.material.HasSubsurfaceScattering() ||
            ObjectAt(isect.material, isect.p()) != int(r.object))
            continue;
        hits[i].exited = 1;
        Normal3f ns = FaceForward(isect.shading.n, d);
        hits[i].n = F3(ns);
        if (r.occlusionEnd > hits[i].t) {
            Ray rest = isect.SpawnRay(d);
            Float tMax = r.occlusionEnd - hits[i].t;
            hits[i].occluded =
                IntersectP(rest, std::isinf(tMax) ? Infinity : tMax * (1 - ShadowEpsilon)) ? 1 : 0;
        }
    }
    nDMSShadowRays += n;
}

void DMSIntegrator::Render() {
    // Pass 1: the translucent objects, the light samples and the camera samples.
    auto t0 = std::chrono::steady_clock::now();
    BuildTranslucentObjects();
    Point3f sceneCenter;
    Float sceneRadius = 1;
    if (aggregate)
        aggregate.Bounds().BoundingSphere(&sceneCenter, &sceneRadius);
    GenerateVpls(sceneRadius);

    Film film = camera.GetFilm();
    pixelBounds = film.PixelBounds();
    spp = samplerPrototype.SamplesPerPixel();
    int64_t nPixelSamples = int64_t(spp) * pixelBounds.Area();
    if (!objects.empty()) {
        // Every pixel sample may be a camera sample: libdms renders them all at once.
        if (nPixelSamples > (int64_t(1) << 31) - 1)
            ErrorExit("Integrator \"%s\": %d x %d pixels x %d samples per pixel are more "
                      "camera samples than libdms takes at once (2^31); reduce the "
                      "resolution or \"pixelsamples\" (or render parts with --pixelbounds).",
                      method, pixelBounds.pMax.x - pixelBounds.pMin.x,
                      pixelBounds.pMax.y - pixelBounds.pMin.y, spp);
        cameraSampleIndex.assign(nPixelSamples, -1);
        // Per pixel sample: which of its pixel's camera samples it uses (-1: none); per
        // pixel: its camera samples, in the order of the pixel's samples.
        std::vector<int16_t> localIndex(nPixelSamples, -1);
        std::vector<std::vector<dmsbridge::CameraSample>> pixelCameraSamples(
            pixelBounds.Area());
        ThreadLocal<Sampler> samplers([this]() { return samplerPrototype.Clone(); });
        int width = pixelBounds.pMax.x - pixelBounds.pMin.x;
        ParallelFor2D(pixelBounds, [&](Bounds2i tileBounds) {
            Sampler &sampler = samplers.Get();
            for (Point2i pPixel : tileBounds) {
                int64_t pixel = int64_t(pPixel.y - pixelBounds.pMin.y) * width +
                                (pPixel.x - pixelBounds.pMin.x);
                std::vector<dmsbridge::CameraSample> &pcs = pixelCameraSamples[pixel];
                for (int sampleIndex = 0; sampleIndex < spp; ++sampleIndex) {
                    sampler.StartPixelSample(pPixel, sampleIndex);
                    // The same sampler dimensions as EvaluatePixelSample() below.
                    Float lu = sampler.Get1D();
                    if (Options->disableWavelengthJitter)
                        lu = 0.5;
                    SampledWavelengths lambda = film.SampleWavelengths(lu);
                    CameraSample cameraSample =
                        GetCameraSample(sampler, pPixel, film.GetFilter());
                    pstd::optional<CameraRayDifferential> cameraRay =
                        camera.GenerateRayDifferential(cameraSample, lambda);
                    if (!cameraRay)
                        continue;
                    pstd::optional<ShapeIntersection> si = Intersect(cameraRay->ray);
                    if (!si || !TranslucentHit(si->intr))
                        continue;
                    const SurfaceInteraction &isect = si->intr;
                    if (Dot(isect.wo, isect.n) <= 0)
                        continue;  // seen from inside the medium
                    uint32_t object = uint32_t(ObjectAt(isect.material, isect.p()));
                    size_t k = 0;
                    while (k < pcs.size() && pcs[k].object != object)
                        ++k;
                    if (k == pcs.size()) {
                        dmsbridge::CameraSample c;
                        c.p = F3(isect.p());
                        c.n = F3(FaceForward(isect.shading.n, isect.n));
                        c.wo = F3(Normalize(isect.wo));
                        c.object = object;
                        pcs.push_back(c);
                    }
                    localIndex[pixel * spp + sampleIndex] = int16_t(k);
                }
            }
        });
        int64_t first = 0;
        for (int64_t pixel = 0; pixel < int64_t(pixelCameraSamples.size()); ++pixel) {
            for (int i = 0; i < spp; ++i)
                if (localIndex[pixel * spp + i] >= 0)
                    cameraSampleIndex[pixel * spp + i] =
                        int32_t(first + localIndex[pixel * spp + i]);
            input.cameraSamples.insert(input.cameraSamples.end(),
                                       pixelCameraSamples[pixel].begin(),
                                       pixelCameraSamples[pixel].end());
            first += pixelCameraSamples[pixel].size();
            pixelCameraSamples[pixel] = {};
        }
    }
    nDMSCameraSamples += input.cameraSamples.size();

    // Run libdms.
    if (!input.cameraSamples.empty()) {
        input.sceneRadius = sceneRadius;
        input.rayEpsilon = 1e-4f * sceneRadius;
        input.seed = Options->seed;
        input.nThreads = Options->nThreads;
        input.visibility.occluded = [this](const dmsbridge::ShadowRay *r, uint8_t *o,
                                           size_t n) { Occluded(r, o, n); };
        input.visibility.exit = [this](const dmsbridge::ExitRay *r, dmsbridge::ExitHit *h,
                                       size_t n) { Exit(r, h, n); };
        input.baseDirectory = "";
        dmsParameters.method = method;
        dmsbridge::Output out;
        try {
            out = dmsbridge::Render(input, dmsParameters);
        } catch (const std::exception &e) {
            ErrorExit("Integrator \"%s\": libdms: %s", method, e.what());
        }
        msRadiance = std::move(out.rgb);
        if (!Options->quiet)
            Printf("dms: %s\n", out.statsSummary);
    }
    input.meshes = {};
    input.cameraSamples = {};
    if (!Options->quiet)
        Printf("dms: pass 1 (objects, %d VPLs, camera samples, libdms) %.3f s\n",
               int(input.vpls.size()),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

    // Pass 2: the image, in pbrt-v4's tiles and waves.
    ImageTileIntegrator::Render();
}

void DMSIntegrator::EvaluatePixelSample(Point2i pPixel, int sampleIndex, Sampler sampler,
                                        ScratchBuffer &scratchBuffer) {
    // As RayIntegrator::EvaluatePixelSample(), with the camera sample's translucent hit
    // shaded from libdms's radiance.
    Float lu = sampler.Get1D();
    if (Options->disableWavelengthJitter)
        lu = 0.5;
    Film film = camera.GetFilm();
    SampledWavelengths lambda = film.SampleWavelengths(lu);
    Filter filter = film.GetFilter();
    CameraSample cameraSample = GetCameraSample(sampler, pPixel, filter);
    pstd::optional<CameraRayDifferential> cameraRay =
        camera.GenerateRayDifferential(cameraSample, lambda);

    SampledSpectrum L(0.);
    VisibleSurface visibleSurface;
    bool initializeVisibleSurface = film.UsesVisibleSurface();
    if (cameraRay) {
        Float rayDiffScale =
            std::max<Float>(.125f, 1 / std::sqrt((Float)sampler.SamplesPerPixel()));
        if (!Options->disablePixelJitter)
            cameraRay->ray.ScaleDifferentials(rayDiffScale);

        int width = pixelBounds.pMax.x - pixelBounds.pMin.x;
        int64_t slot = (int64_t(pPixel.y - pixelBounds.pMin.y) * width +
                        (pPixel.x - pixelBounds.pMin.x)) * spp + sampleIndex;
        int32_t index = cameraSampleIndex.empty() ? -1 : cameraSampleIndex[slot];
        pstd::optional<ShapeIntersection> si;
        if (index >= 0)
            si = Intersect(cameraRay->ray);
        if (index >= 0 && si && TranslucentHit(si->intr)) {
            // Translucent camera hit: emission, the boundary's specular reflection (as
            // volpath would sample it, then volpath beyond) and libdms's multiple (and
            // single) scattering, upsampled from RGB as pbrt-v4 upsamples emitted RGB.
            SurfaceInteraction &isect = si->intr;
            L += isect.Le(-cameraRay->ray.d, lambda);
            BSDF bsdf = isect.GetBSDF(cameraRay->ray, lambda, camera, scratchBuffer, sampler);
            if (bsdf) {
                Vector3f wo = isect.wo;
                Float uc = sampler.Get1D();
                Point2f u = sampler.Get2D();
                pstd::optional<BSDFSample> bs = bsdf.Sample_f(
                    wo, uc, u, TransportMode::Radiance, BxDFReflTransFlags::Reflection);
                if (bs && bs->pdf > 0) {
                    RayDifferential r =
                        isect.SpawnRay(cameraRay->ray, bsdf, bs->wi, bs->flags, bs->eta);
                    SampledSpectrum beta = bs->f * AbsDot(bs->wi, isect.shading.n) / bs->pdf;
                    if (beta)
                        L += beta * volPath->Li(r, lambda, sampler, scratchBuffer, nullptr);
                }
            }
            RGB rgb(std::max(0.f, msRadiance[3 * index]), std::max(0.f, msRadiance[3 * index + 1]),
                    std::max(0.f, msRadiance[3 * index + 2]));
            if (rgb.r > 0 || rgb.g > 0 || rgb.b > 0)
                L += RGBIlluminantSpectrum(*colorSpace, rgb).Sample(lambda);
            if (initializeVisibleSurface)
                visibleSurface = VisibleSurface(isect, SampledSpectrum(0.f), lambda);
        } else
            L = volPath->Li(cameraRay->ray, lambda, sampler, scratchBuffer,
                            initializeVisibleSurface ? &visibleSurface : nullptr);
        L *= cameraRay->weight;

        if (L.HasNaNs()) {
            LOG_ERROR("Not-a-number radiance value returned for pixel (%d, "
                      "%d), sample %d. Setting to black.",
                      pPixel.x, pPixel.y, sampleIndex);
            L = SampledSpectrum(0.f);
        } else if (IsInf(L.y(lambda))) {
            LOG_ERROR("Infinite radiance value returned for pixel (%d, %d), "
                      "sample %d. Setting to black.",
                      pPixel.x, pPixel.y, sampleIndex);
            L = SampledSpectrum(0.f);
        }
    }
    film.AddSample(pPixel, L, lambda, &visibleSurface, cameraSample.filterWeight);
}

std::string DMSIntegrator::ToString() const {
    return StringPrintf("[ DMSIntegrator method: %s envVpls: %d envImportance: %s "
                        "areaVpls: %d indirectVpls: %d vplDepth: %d vplClamp: %f ]",
                        method, envVpls, envImportance, areaVpls, indirectVpls, vplDepth,
                        vplClamp);
}

std::unique_ptr<DMSIntegrator> DMSIntegrator::Create(
    const std::string &name, const ParameterDictionary &parameters,
    const RGBColorSpace *colorSpace, Camera camera, Sampler sampler, Primitive aggregate,
    std::vector<Light> lights, const FileLoc *loc) {
    // Every parameter of libdms's docs/integrator.md, as libdms's own host reads them
    // (pbrt_integration/src/integrator.cpp); the parameters of the other methods are read
    // too, so that a scene written for one method renders with another.
    dmsbridge::Parameters p = dmsbridge::DefaultParameters();
    p.method = name;
    int envVpls = parameters.GetOneInt("envvpls", 1024);
    std::string envSampling = parameters.GetOneString("envsampling", "uniform");
    if (envSampling != "uniform" && envSampling != "importance")
        ErrorExit(loc, "\"envsampling\" must be \"uniform\" or \"importance\", not \"%s\"",
                  envSampling);
    int areaVpls = parameters.GetOneInt("areavpls", 256);
    int indirectVpls = parameters.GetOneInt("indirectvpls", 1024);
    int vplDepth = parameters.GetOneInt("vpldepth", 5);
    Float vplClamp = parameters.GetOneFloat("vplclamp", 0.01f);
    if (envVpls < 0 || areaVpls < 0 || indirectVpls < 0 || vplDepth < 0 || vplClamp < 0)
        ErrorExit(loc, "\"envvpls\", \"areavpls\", \"indirectvpls\", \"vpldepth\" and "
                       "\"vplclamp\" must be >= 0");

    // Parameters of libdms's host that pbrt-v4's integrator does not use: non-translucent
    // surfaces are rendered by pbrt-v4's volpath (not by VPLs: "diffuseshading", "mrcs*"),
    // eye rays do not pass through translucent objects ("transmission") and photon paths
    // end at translucent surfaces ("translucentlight", "translucentsplit",
    // "translucenthits"). They are accepted, as libdms's host accepts another method's.
    std::vector<std::string> notUsed;
    auto noteString = [&](const char *n, const char *def) {
        if (parameters.GetOneString(n, def) != def)
            notUsed.push_back(n);
    };
    auto noteInt = [&](const char *n, int def) {
        if (parameters.GetOneInt(n, def) != def)
            notUsed.push_back(n);
    };
    auto noteBool = [&](const char *n, bool def) {
        if (parameters.GetOneBool(n, def) != def)
            notUsed.push_back(n);
    };
    noteString("diffuseshading", "mrcs");
    noteInt("mrcsrows", 300);
    noteInt("mrcsclusters", 300);
    noteBool("transmission", true);
    noteBool("translucentlight", true);
    noteInt("translucentsplit", 1);
    noteInt("translucenthits", 256);
    for (const std::string &n : notUsed)
        Warning(parameters.loc(n),
                "\"%s\": has no effect in pbrt-v4's Integrator \"%s\" (libdms's host only).",
                n, name);

    p.sampleRadius = parameters.GetOneFloat("sampleradius", p.sampleRadius);
    p.surfaceSamples = parameters.GetOneInt("surfacesamples", int(p.surfaceSamples));
    p.radiusPerMfp = parameters.GetOneFloat("radiuspermfp", p.radiusPerMfp);
    p.exitNormalization = parameters.GetOneString("exitnormalization", p.exitNormalization);
    p.kernel = parameters.GetOneString("kernel", p.kernel);
    p.sampleAreas = parameters.GetOneString("sampleareas", p.sampleAreas);
    p.footprintKernel = parameters.GetOneBool("footprintkernel", p.footprintKernel);
    p.singleScattering = parameters.GetOneBool("singlescattering", p.singleScattering);
    p.singleScatteringSamples =
        parameters.GetOneInt("singlescatteringsamples", p.singleScatteringSamples);
    // dms
    p.surfaceClusters = parameters.GetOneInt("surfaceclusters", p.surfaceClusters);
    p.surfaceClusterSamples =
        parameters.GetOneInt("surfaceclustersamples", p.surfaceClusterSamples);
    p.cameraClusters = parameters.GetOneInt("cameraclusters", p.cameraClusters);
    p.sparseSamples = parameters.GetOneInt("sparsesamples", p.sparseSamples);
    p.sparseDensity = parameters.GetOneFloat("sparsedensity", p.sparseDensity);
    p.cullFraction = parameters.GetOneFloat("cullfraction", p.cullFraction);
    p.thresholdFloor = parameters.GetOneFloat("thresholdfloor", p.thresholdFloor);
    p.knn = parameters.GetOneInt("knn", p.knn);
    p.epsilon = parameters.GetOneFloat("epsilon", p.epsilon);
    p.delta = parameters.GetOneFloat("delta", p.delta);
    p.relativeThresholds = parameters.GetOneBool("relativethresholds", p.relativeThresholds);
    p.selective = parameters.GetOneBool("selective", p.selective);
    p.normalCones = parameters.GetOneBool("normalcones", p.normalCones);
    // Shared by dms and jb in the scene format, each with its own default.
    bool isJB = name == "jb";
    int lightClusters = parameters.GetOneInt(
        "lightclusters", isJB ? p.jbLightClusters : p.lightClusters);
    bool exactLights =
        parameters.GetOneBool("exactlights", isJB ? p.jbExactLights : p.exactLights);
    int lightSliceSamples = parameters.GetOneInt(
        "lightslicesamples", isJB ? p.jbLightSliceSamples : p.lightSliceSamples);
    int lightSliceReps =
        parameters.GetOneInt("lightslicereps", isJB ? p.jbLightSliceReps : p.lightSliceReps);
    auto given = [&](const char *n) { return parameters.loc(n) != nullptr; };
    if (given("lightclusters"))
        p.lightClusters = p.jbLightClusters = lightClusters;
    if (given("exactlights"))
        p.exactLights = p.jbExactLights = exactLights;
    if (given("lightslicesamples"))
        p.lightSliceSamples = p.jbLightSliceSamples = lightSliceSamples;
    if (given("lightslicereps"))
        p.lightSliceReps = p.jbLightSliceReps = lightSliceReps;
    // jb
    p.maxError = parameters.GetOneFloat("maxerror", p.maxError);
    p.slices = parameters.GetOneInt("slices", p.slices);
    // arbree
    p.relError = parameters.GetOneFloat("relerror", p.relError);
    p.maxCut = parameters.GetOneInt("maxcut", p.maxCut);
    p.cacheSize = parameters.GetOneInt("cachesize", int(p.cacheSize));
    std::string why = dmsbridge::Validate(p);
    if (!why.empty())
        ErrorExit(loc, "Integrator \"%s\": %s", name, why);

    // Everything that is not a translucent camera hit (and everything seen in a translucent
    // surface's mirror reflection) is rendered by pbrt-v4's VolPathIntegrator, which also
    // reads its own parameters ("maxdepth", "lightsampler", "regularize").
    std::unique_ptr<VolPathIntegrator> volPath =
        VolPathIntegrator::Create(parameters, camera, sampler, aggregate, lights, loc);
    return std::make_unique<DMSIntegrator>(name, std::move(p), envVpls,
                                           envSampling == "importance", areaVpls,
                                           indirectVpls, vplDepth, vplClamp, colorSpace,
                                           camera, sampler, aggregate, lights,
                                           std::move(volPath));
}

}  // namespace pbrt
