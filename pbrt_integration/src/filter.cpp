// Pixel reconstruction filters (see filter.h).
#include <dms_pbrt/filter.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <dms_pbrt/file_loc.h>

namespace dms::pbrt {
namespace {
constexpr int kIntervals = 1024;

double Gaussian(double x, double sigma) {
    return std::exp(-x * x / (2 * sigma * sigma)) / (std::sqrt(2 * std::numbers::pi) * sigma);
}
}  // namespace

bool PixelFilterOptions::IsValid(std::string *why) const {
    auto ok = [](float v) { return std::isfinite(v) && v > 0; };
    if (!ok(xRadius) || !ok(yRadius)) {
        if (why) *why = "filter radii must be positive and finite";
        return false;
    }
    if (type == Type::Gaussian && !ok(sigma)) {
        if (why) *why = "gaussian filter: sigma must be positive and finite";
        return false;
    }
    return true;
}

PixelFilter::PixelFilter(const PixelFilterOptions &options) : options_(options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    x_ = MakeTable(options.xRadius);
    y_ = MakeTable(options.yRadius);
}

double PixelFilter::Evaluate1D(double x, float radius) const {
    const double r = radius;
    if (std::abs(x) > r) return 0;
    switch (options_.type) {
    case PixelFilterOptions::Type::Box: return 1;
    case PixelFilterOptions::Type::Triangle: return std::max(0.0, r - std::abs(x));
    case PixelFilterOptions::Type::Gaussian:
        return std::max(0.0, Gaussian(x, options_.sigma) - Gaussian(r, options_.sigma));
    }
    return 0;
}

float PixelFilter::Evaluate(float x, float y) const {
    return float(Evaluate1D(x, options_.xRadius) * Evaluate1D(y, options_.yRadius));
}

PixelFilter::Table PixelFilter::MakeTable(float radius) const {
    Table t;
    t.radius = radius;
    t.f.resize(kIntervals + 1);
    t.cdf.resize(kIntervals + 1);
    const double h = 2.0 * radius / kIntervals;
    for (int i = 0; i <= kIntervals; ++i) t.f[size_t(i)] = Evaluate1D(-radius + i * h, radius);
    if (options_.type == PixelFilterOptions::Type::Box) t.f.assign(t.f.size(), 1.0);
    t.cdf[0] = 0;
    for (int i = 0; i < kIntervals; ++i)
        t.cdf[size_t(i) + 1] = t.cdf[size_t(i)] + 0.5 * h * (t.f[size_t(i)] + t.f[size_t(i) + 1]);
    const double total = t.cdf.back();
    for (double &c : t.cdf) c /= total;
    for (double &v : t.f) v /= total;  // density at the nodes
    return t;
}

double PixelFilter::Table::Sample(double u) const {
    u = std::clamp(u, 0.0, 1.0);
    size_t i = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    i = std::clamp<size_t>(i, 1, cdf.size() - 1) - 1;
    const double h = 2.0 * radius / kIntervals;
    const double a = f[i], b = f[i + 1];
    const double du = u - cdf[i];  // area to cover within the interval
    // Density a + (b - a) s / h on [0, h]: a s + (b - a) s^2 / (2h) = du.
    double s;
    const double k = (b - a) / h;
    if (std::abs(k) < 1e-12 * std::max(a, 1e-300)) {
        s = a > 0 ? du / a : 0.5 * h;
    } else {
        double disc = std::max(a * a + 2 * k * du, 0.0);
        s = (std::sqrt(disc) - a) / k;
    }
    s = std::clamp(s, 0.0, h);
    return -radius + double(i) * h + s;
}

std::array<float, 2> PixelFilter::Sample(float u0, float u1) const {
    return {float(x_.Sample(u0)), float(y_.Sample(u1))};
}

PixelFilter PixelFilter::Create(const SceneEntity &e, std::vector<std::string> *notes) {
    const ParameterDictionary &pd = e.parameters;
    const std::string ctx = "PixelFilter \"" + e.name + "\"";
    PixelFilterOptions o;
    auto radii = [&](float def) {
        o.xRadius = pd.GetOneFloat("xradius", def);
        o.yRadius = pd.GetOneFloat("yradius", def);
        for (const char *n : {"xradius", "yradius"}) {
            float v = pd.GetOneFloat(n, def);
            if (!(std::isfinite(v) && v > 0))
                throw SceneError(pd.Loc(n), ctx + ": \"" + std::string(n) + "\" must be positive and finite");
        }
    };
    if (e.name == "gaussian") {
        o.type = PixelFilterOptions::Type::Gaussian;
        radii(1.5f);
        o.sigma = pd.GetOneFloat("sigma", 0.5f);
        if (!(std::isfinite(o.sigma) && o.sigma > 0))
            throw SceneError(pd.Loc("sigma"), ctx + ": \"sigma\" must be positive and finite");
    } else if (e.name == "box") {
        o.type = PixelFilterOptions::Type::Box;
        radii(0.5f);
    } else if (e.name == "triangle") {
        o.type = PixelFilterOptions::Type::Triangle;
        radii(2.f);
    } else if (e.name == "mitchell" || e.name == "sinc") {
        std::string note = pd.NoteNotUsed({"xradius", "yradius", "B", "C", "tau"}, ctx,
                                          "not implemented, the default \"gaussian\" (radius 1.5, sigma 0.5) "
                                          "is used; not used");
        if (note.empty())
            note = e.loc.ToString() + ": note: " + ctx +
                   ": not implemented, the default \"gaussian\" (radius 1.5, sigma 0.5) is used";
        if (notes) notes->push_back(note);
    } else {
        throw SceneError(e.loc, "unknown pixel filter \"" + e.name +
                                    "\" (pbrt-v4's: \"gaussian\", \"box\", \"triangle\", \"mitchell\", \"sinc\")");
    }
    return PixelFilter(o);
}

}  // namespace dms::pbrt
