// fit_args.cpp: see fit_args.h.
#include "fit_args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace dms::fit {

double ParseDoubleStrict(const std::string &text, const std::string &what) {
    if (text.empty()) throw ArgError(what + ": empty number");
    errno = 0;
    char *end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
        throw ArgError(what + ": '" + text + "' is not a finite number");
    return v;
}

std::vector<double> ParseList(const std::string &text, const std::string &what) {
    std::vector<double> out;
    size_t start = 0;
    while (true) {
        const size_t comma = text.find(',', start);
        out.push_back(ParseDoubleStrict(text.substr(start, comma - start), what));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

std::array<double, 3> ParseTriple(const std::string &text, const std::string &what) {
    const std::vector<double> v = ParseList(text, what);
    if (v.size() == 1) return {v[0], v[0], v[0]};
    if (v.size() != 3)
        throw ArgError(what + ": expected r,g,b (or one value), got '" + text + "'");
    return {v[0], v[1], v[2]};
}

namespace {

/// A validator that runs `parse` on the option's text and reports its ArgError.
template <typename F>
CLI::Validator FromParser(const char *description, F parse) {
    return CLI::Validator(
        [parse](std::string &text) -> std::string {
            try {
                parse(text, "value");
                return {};
            } catch (const ArgError &e) {
                return e.what();
            }
        },
        description);
}

}  // namespace

CLI::Validator FiniteNumber() { return FromParser("NUMBER", ParseDoubleStrict); }
CLI::Validator NumberList() { return FromParser("LIST", ParseList); }
CLI::Validator RgbTriple() { return FromParser("R,G,B", ParseTriple); }

void AddMediumOptions(CLI::App *cmd, const MediumOptionFields &f) {
    cmd->add_option("--medium", f.medium,
                    "a measured medium by its pbrt-v4 name (Marble, Skin1, 'Regular Milk'); "
                    "coefficients in mm^-1, the table's eta unless --eta is given");
    cmd->add_option("--sigma-a", f.sigmaA,
                    "absorption coefficient, 1/length (r,g,b or one value for all three)")
        ->check(RgbTriple());
    cmd->add_option("--sigma-s-prime", f.sigmaSPrime,
                    "reduced scattering coefficient sigma_s (1 - g), 1/length (r,g,b or one value)")
        ->check(RgbTriple());
    cmd->add_option("--eta", f.eta, "n_medium / n_outside (default: the medium's, else 1.33)")
        ->check(FiniteNumber());
    cmd->add_option("--scale", f.scale,
                    "multiplies the coefficients (pbrt-v4 'scale'; 1000 for a table medium in a "
                    "scene modelled in metres; default 1)")
        ->check(FiniteNumber());
}

}  // namespace dms::fit
