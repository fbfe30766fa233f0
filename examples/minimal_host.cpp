// minimal_host: another renderer's view of libdms. Uses nothing but libdms's public headers:
// its own geometry (a unit cube of marble), its own light samples, its own camera samples and
// its own visibility callback (a floating triangle that shadows part of the cube). Renders the
// multiple-scattering term with Dual-Matrix Sampling and checks it against the exact reference.
#include <cmath>
#include <cstdio>
#include <vector>

#include <dms/dms.h>
#include <dms/diffusion/media.h>

using namespace dms;

namespace {

// A cube [-1,1]^3 with counter-clockwise (outward) triangles.
void MakeCube(std::vector<Vec3f> *p, std::vector<uint32_t> *idx) {
    for (int i = 0; i < 8; ++i) p->push_back({i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f});
    const uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto &f : faces)
        for (uint32_t k : {f[0], f[1], f[2], f[0], f[2], f[3]}) idx->push_back(k);
}

// The host's ray tracer: one occluding triangle above the cube's +x half.
class TriangleOccluder final : public Visibility {
  public:
    void Occluded(std::span<const ShadowRay> rays, std::span<uint8_t> occluded) const override {
        for (size_t i = 0; i < rays.size(); ++i) occluded[i] = Hits(rays[i]);
    }

  private:
    bool Hits(const ShadowRay &r) const {  // Moller-Trumbore
        Vec3f e1 = b - a, e2 = c - a, pv = Cross(r.d, e2);
        float det = Dot(e1, pv);
        if (std::abs(det) < 1e-12f) return false;
        Vec3f tv = r.o - a;
        float u = Dot(tv, pv) / det;
        Vec3f qv = Cross(tv, e1);
        float v = Dot(r.d, qv) / det, t = Dot(e2, qv) / det;
        return u >= 0 && v >= 0 && u + v <= 1 && t > r.tMin && t < r.tMax;
    }
    Vec3f a{0.2f, 3, -4}, b{0.2f, 3, 4}, c{6, 3, 0};
};

}  // namespace

int main() {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
    MakeCube(&positions, &indices);
    TranslucentObject cube{{positions, indices, {}}, 0};

    // Marble from the measured table, in a scene where 1 unit = 10 mm.
    MeasuredMedium marble = *FindMeasuredMedium("Marble");
    DiffusionProfile profile = DiffusionProfile::Create(
        ProfileModel::BetterDipole, ScaleCoefficients(marble, 10.f), MomentsMode::Exact);

    // Light samples: a sun from above and a ring of omni lights.
    std::vector<Vpl> lights{{VplType::Directional, Normalize(Vec3f(0.3f, 1, 0.2f)), {}, RGB(3.f)}};
    for (int k = 0; k < 16; ++k) {
        float phi = 2 * 3.14159265f * k / 16;
        lights.push_back({VplType::Omni, {4 * std::cos(phi), 1.5f, 4 * std::sin(phi)}, {}, RGB(2.f)});
    }

    // Camera samples: a 24 x 24 grid on the top face, seen from straight above.
    std::vector<CameraSample> camera;
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 24; ++j)
            camera.push_back({{-0.96f + 0.08f * i, 1, -0.96f + 0.08f * j}, {0, 1, 0}, {0, 1, 0}, 0});

    TriangleOccluder visibility;
    SceneInput scene;
    scene.objects = {&cube, 1};
    scene.media = {&profile, 1};
    scene.lights = lights;
    scene.cameraSamples = camera;
    scene.visibility = &visibility;
    scene.sceneRadius = 5;
    scene.rayEpsilon = 1e-4f;

    CommonOptions common;
    common.surfaceSamplesPerObject = 20000;
    common.vplClampDistance = 0.05f;
    DualMatrixOptions dmsOptions;
    dmsOptions.surfaceClusters = 256;
    dmsOptions.cameraClusters = 64;

    Result dmsResult = Render(scene, common, dmsOptions);
    Result reference = Render(scene, common, ReferenceOptions{});

    double err2 = 0, sum = 0;
    for (size_t i = 0; i < camera.size(); ++i) {
        double d = Average(dmsResult.radiance[i] - reference.radiance[i]);
        err2 += d * d;
        sum += Average(reference.radiance[i]);
    }
    double mean = sum / camera.size(), rmse = std::sqrt(err2 / camera.size());
    std::printf("minimal_host: %lld surface samples, %lld with accurate irradiance (DMS)\n",
                (long long)dmsResult.stats.counts.surfaceSamples,
                (long long)dmsResult.stats.counts.irradianceFull);
    std::printf("minimal_host: mean radiance %.5g, DMS RMSE/mean vs reference %.4f\n", mean,
                rmse / mean);
    bool ok = mean > 0 && std::isfinite(rmse) && rmse / mean < 0.05;
    std::printf("minimal_host: %s\n", ok ? "OK" : "FAILED");
    return ok ? 0 : 1;
}
