// fit_args.cpp: see fit_args.h.
#include "fit_args.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace dms::fit {

double ParseDoubleStrict(const std::string &text, const std::string &what) {
    if (text.empty()) throw ArgError(what + ": empty number");
    errno = 0;
    char *end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
        throw ArgError(what + ": '" + text + "' is not a finite number");
    return v;
}

ParsedArgs::ParsedArgs(std::span<const std::string> args, const std::vector<std::string> &valued,
                       const std::vector<std::string> &flags) {
    auto contains = [](const std::vector<std::string> &v, const std::string &s) {
        return std::find(v.begin(), v.end(), s) != v.end();
    };
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string &a = args[i];
        if (a.rfind("--", 0) != 0) throw ArgError("unexpected argument '" + a + "'");
        std::string name = a.substr(2), value;
        bool inlineValue = false;
        if (auto eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inlineValue = true;
        }
        if (contains(flags, name)) {
            if (inlineValue) throw ArgError("--" + name + " takes no value");
        } else if (contains(valued, name)) {
            if (!inlineValue) {
                if (i + 1 >= args.size()) throw ArgError("--" + name + " needs a value");
                value = args[++i];
            }
        } else {
            throw ArgError("unknown option '--" + name + "'");
        }
        if (values.count(name)) throw ArgError("--" + name + " given twice");
        values[name] = value;
    }
}

std::optional<std::string> ParsedArgs::Get(const std::string &name) const {
    auto it = values.find(name);
    if (it == values.end()) return std::nullopt;
    return it->second;
}

std::optional<double> ParsedArgs::GetDouble(const std::string &name) const {
    auto v = Get(name);
    if (!v) return std::nullopt;
    return ParseDoubleStrict(*v, "--" + name);
}

std::optional<int> ParsedArgs::GetInt(const std::string &name) const {
    auto v = Get(name);
    if (!v) return std::nullopt;
    double d = ParseDoubleStrict(*v, "--" + name);
    if (d != std::floor(d) || std::abs(d) > 1e9)
        throw ArgError("--" + name + ": '" + *v + "' is not an integer");
    return int(d);
}

std::optional<std::array<double, 3>> ParsedArgs::GetTriple(const std::string &name) const {
    auto v = Get(name);
    if (!v) return std::nullopt;
    std::vector<std::string> parts;
    size_t start = 0;
    while (true) {
        size_t comma = v->find(',', start);
        parts.push_back(v->substr(start, comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (parts.size() != 1 && parts.size() != 3)
        throw ArgError("--" + name + ": expected r,g,b (or one value), got '" + *v + "'");
    std::array<double, 3> out;
    for (int c = 0; c < 3; ++c)
        out[c] = ParseDoubleStrict(parts[parts.size() == 1 ? 0 : c], "--" + name);
    return out;
}

}  // namespace dms::fit
