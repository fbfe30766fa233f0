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

}  // namespace dms::fit
