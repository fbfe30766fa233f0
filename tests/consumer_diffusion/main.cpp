// Uses only libdms's diffusion headers and library: a measured medium, its better-dipole
// profile, and the closed-form total diffuse reflectance against the profile integrated
// numerically (both from the installed library).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include <dms/diffusion/media.h>
#include <dms/diffusion/profile.h>

int main() {
    const std::optional<dms::MeasuredMedium> marble = dms::FindMeasuredMedium("Marble");
    if (!marble) {
        std::fprintf(stderr, "consumer_diffusion: no Marble in the media table\n");
        return 1;
    }
    const dms::DiffusionProfile p = dms::DiffusionProfile::Create(
        dms::ProfileModel::BetterDipole, dms::ScaleCoefficientsDouble(*marble, 1.0),
        dms::MomentsMode::Exact);
    // Integral of 2 pi r R_d(r) dr over a log grid (trapezoid): within 1% of the closed form.
    double integral = 0, rPrev = 0, fPrev = 0;
    for (int i = 0; i <= 4000; ++i) {
        const double r = 1e-5 * std::pow(1e9, i / 4000.0);
        const double f = 2 * std::numbers::pi * r * p.RdDouble(r)[1];
        integral += 0.5 * (f + fPrev) * (r - rPrev);
        rPrev = r;
        fPrev = f;
    }
    const double total = p.TotalReflectanceDouble()[1];
    if (!(total > 0 && total < 1 && std::abs(integral / total - 1) < 0.01)) {
        std::fprintf(stderr, "consumer_diffusion: integral %g against total %g\n", integral, total);
        return 1;
    }
    std::printf("consumer_diffusion: Marble green total diffuse reflectance %.6f\n", total);
    return 0;
}
