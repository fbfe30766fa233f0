// profile_io.cpp: the versioned JSON profile files (dms/diffusion/profile_io.h). nlohmann_json is a private
// dependency of libdms: it never appears in a public header.
#include <dms/diffusion/profile_io.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace dms {
namespace {

using nlohmann::json;

constexpr const char *kFormat = "dms-profile";
constexpr const char *kChannelNames[3] = {"R", "G", "B"};

const char *ScaleMeaning(FittedModel m) {
    switch (m) {
    case FittedModel::Burley: return "d: length (R = A (exp(-r/d) + exp(-r/(3d))) / (8 pi d r))";
    case FittedModel::ExpSum: return "s_i: lengths (R = sum w_i exp(-r/s_i) / (2 pi s_i^2))";
    case FittedModel::GaussSum:
        return "v_i: variances, length^2 (R = sum w_i exp(-r^2/(2 v_i)) / (2 pi v_i))";
    }
    return "";
}

/// Written with insertion order kept (format and version first), read with the plain json type.
using ordered_json = nlohmann::ordered_json;

ordered_json QualityToJson(const ProfileFitQuality &q) {
    return ordered_json{{"max_rel_error", q.maxRelError},
                {"rms_rel_error", q.rmsRelError},
                {"energy_rel_error", q.energyRelError},
                {"radius_range", {q.radiusMin, q.radiusMax}},
                {"iterations", q.iterations},
                {"termination", q.termination}};
}

/// Error helper: "<origin>: <msg>".
[[noreturn]] void Fail(std::string_view origin, const std::string &msg) {
    throw std::runtime_error(std::string(origin) + ": " + msg);
}

/// "\"key\"<where>", built by appending (GCC 12 warns falsely on "lit" + std::string(..)).
std::string KeyWhere(const char *key, const std::string &where) {
    std::string s = "\"";
    s += key;
    s += '"';
    s += where;
    return s;
}

const json &Require(const json &j, const char *key, std::string_view origin,
                    const std::string &where) {
    auto it = j.find(key);
    if (it == j.end()) Fail(origin, "missing required key " + KeyWhere(key, where));
    return *it;
}

double RequireNumber(const json &j, const char *key, std::string_view origin,
                     const std::string &where) {
    const json &v = Require(j, key, origin, where);
    if (!v.is_number()) Fail(origin, KeyWhere(key, where) + " must be a number");
    return v.get<double>();
}

double OptionalNumber(const json &j, const char *key, double fallback, std::string_view origin,
                      const std::string &where) {
    auto it = j.find(key);
    if (it == j.end() || it->is_null()) return fallback;
    if (!it->is_number())
        Fail(origin, KeyWhere(key, where) + " must be a number");
    return it->get<double>();
}

std::string OptionalString(const json &j, const char *key, std::string fallback,
                           std::string_view origin) {
    auto it = j.find(key);
    if (it == j.end() || it->is_null()) return fallback;
    if (!it->is_string()) Fail(origin, KeyWhere(key, "") + " must be a string");
    return it->get<std::string>();
}

std::vector<double> RequireNumberArray(const json &j, const char *key, std::string_view origin,
                                       const std::string &where) {
    const json &v = Require(j, key, origin, where);
    if (!v.is_array()) Fail(origin, KeyWhere(key, where) + " must be an array");
    std::vector<double> out;
    for (const json &e : v) {
        if (!e.is_number())
            Fail(origin, KeyWhere(key, where) + " must hold numbers only");
        out.push_back(e.get<double>());
    }
    return out;
}

ProfileFitQuality QualityFromJson(const json &j, std::string_view origin, const std::string &w) {
    ProfileFitQuality q;
    if (!j.is_object()) Fail(origin, "\"fit\"" + w + " must be an object");
    q.maxRelError = OptionalNumber(j, "max_rel_error", 0, origin, w);
    q.rmsRelError = OptionalNumber(j, "rms_rel_error", 0, origin, w);
    q.energyRelError = OptionalNumber(j, "energy_rel_error", 0, origin, w);
    q.iterations = int(OptionalNumber(j, "iterations", 0, origin, w));
    q.termination = OptionalString(j, "termination", "", origin);
    if (auto it = j.find("radius_range"); it != j.end()) {
        if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
            Fail(origin, "\"radius_range\"" + w + " must be [min, max]");
        q.radiusMin = (*it)[0].get<double>();
        q.radiusMax = (*it)[1].get<double>();
    }
    return q;
}

}  // namespace

const char *FittedModelName(FittedModel m) {
    switch (m) {
    case FittedModel::Burley: return "burley";
    case FittedModel::ExpSum: return "exp-sum";
    case FittedModel::GaussSum: return "gauss-sum";
    }
    return "unknown";
}

bool ParseFittedModel(std::string_view name, FittedModel *m) {
    for (FittedModel c : {FittedModel::Burley, FittedModel::ExpSum, FittedModel::GaussSum})
        if (name == FittedModelName(c)) {
            *m = c;
            return true;
        }
    return false;
}

FittedProfileParams ProfileFile::Params() const {
    FittedProfileParams p;
    p.model = model;
    p.eta = float(eta);
    for (int c = 0; c < 3; ++c) {
        p.channels[c].weights = channels[c].weights;
        p.channels[c].scales = channels[c].scales;
        p.meanFreePath[c] = float(channels[c].meanFreePath);
    }
    return p;
}

bool ProfileFile::IsValid(std::string *why) const {
    auto fail = [&](const std::string &msg) {
        if (why) *why = msg;
        return false;
    };
    if (version < 1 || version > kProfileFileVersion)
        return fail("unsupported profile file version " + std::to_string(version) +
                    " (this library reads 1.." + std::to_string(kProfileFileVersion) + ")");
    if (!(std::isfinite(eta) && eta > 0)) return fail("eta must be finite and > 0");
    if (!(std::isfinite(scale) && scale > 0)) return fail("scale must be finite and > 0");
    for (int c = 0; c < 3; ++c) {
        const ProfileFileChannel &ch = channels[c];
        const ProfileFitQuality &q = ch.quality;
        for (double v : {ch.meanFreePath, ch.sigma_a, ch.sigma_s_prime, ch.referenceTotal,
                         q.maxRelError, q.rmsRelError, q.energyRelError, q.radiusMin,
                         q.radiusMax})
            if (!std::isfinite(v))
                return fail(std::string("channel ") + kChannelNames[c] + ": non-finite value");
        if (!(ch.meanFreePath > 0))
            return fail(std::string("channel ") + kChannelNames[c] + ": mean_free_path must be > 0");
    }
    return Params().IsValid(why);
}

std::string ProfileFileToJson(const ProfileFile &f) {
    std::string why;
    if (!f.IsValid(&why)) throw std::invalid_argument("ProfileFileToJson: " + why);
    ordered_json channels = ordered_json::array();
    for (int c = 0; c < 3; ++c) {
        const ProfileFileChannel &ch = f.channels[c];
        channels.push_back(ordered_json{{"name", kChannelNames[c]},
                                {"weights", ch.weights},
                                {"scales", ch.scales},
                                {"mean_free_path", ch.meanFreePath},
                                {"sigma_a", ch.sigma_a},
                                {"sigma_s_prime", ch.sigma_s_prime},
                                {"reference_total", ch.referenceTotal},
                                {"fit", QualityToJson(ch.quality)}});
    }
    ordered_json j = {{"format", kFormat},
              {"version", f.version},
              {"generator", f.generator},
              {"medium", f.medium},
              {"reference_model", f.referenceModel},
              {"moments", f.moments},
              {"eta", f.eta},
              {"length_unit", f.lengthUnit},
              {"scale", f.scale},
              {"model", FittedModelName(f.model)},
              {"scale_meaning", ScaleMeaning(f.model)},
              {"channels", channels}};
    return j.dump(2) + "\n";
}

ProfileFile ProfileFileFromJson(std::string_view text, std::string_view origin) {
    json j;
    try {
        j = json::parse(text.begin(), text.end());
    } catch (const json::exception &e) {
        Fail(origin, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) Fail(origin, "a profile file must be a JSON object");
    const json &format = Require(j, "format", origin, "");
    if (!format.is_string() || format.get<std::string>() != kFormat)
        Fail(origin, "\"format\" must be \"" + std::string(kFormat) + "\"");
    const json &version = Require(j, "version", origin, "");
    if (!version.is_number_integer()) Fail(origin, "\"version\" must be an integer");
    ProfileFile f;
    f.version = version.get<int>();
    if (f.version > kProfileFileVersion)
        Fail(origin, "profile file version " + std::to_string(f.version) +
                         " is newer than this library supports (" +
                         std::to_string(kProfileFileVersion) + ")");
    const json &model = Require(j, "model", origin, "");
    if (!model.is_string() || !ParseFittedModel(model.get<std::string>(), &f.model))
        Fail(origin, "\"model\" must be \"burley\", \"exp-sum\" or \"gauss-sum\"");
    f.eta = RequireNumber(j, "eta", origin, "");
    f.medium = OptionalString(j, "medium", "", origin);
    f.referenceModel = OptionalString(j, "reference_model", "", origin);
    f.moments = OptionalString(j, "moments", "", origin);
    f.lengthUnit = OptionalString(j, "length_unit", "scene", origin);
    f.generator = OptionalString(j, "generator", "", origin);
    f.scale = OptionalNumber(j, "scale", 1, origin, "");
    const json &channels = Require(j, "channels", origin, "");
    if (!channels.is_array() || channels.size() != 3)
        Fail(origin, "\"channels\" must be an array of 3 objects (R, G, B)");
    for (int c = 0; c < 3; ++c) {
        const json &cj = channels[c];
        std::string where = std::string(" in channel ") + kChannelNames[c];
        if (!cj.is_object())
            Fail(origin, std::string("channel ") + kChannelNames[c] + " must be an object");
        ProfileFileChannel &ch = f.channels[c];
        ch.weights = RequireNumberArray(cj, "weights", origin, where);
        ch.scales = RequireNumberArray(cj, "scales", origin, where);
        ch.meanFreePath = RequireNumber(cj, "mean_free_path", origin, where);
        ch.sigma_a = OptionalNumber(cj, "sigma_a", 0, origin, where);
        ch.sigma_s_prime = OptionalNumber(cj, "sigma_s_prime", 0, origin, where);
        ch.referenceTotal = OptionalNumber(cj, "reference_total", 0, origin, where);
        if (auto it = cj.find("fit"); it != cj.end()) ch.quality = QualityFromJson(*it, origin, where);
    }
    std::string why;
    if (!f.IsValid(&why)) Fail(origin, why);
    return f;
}

void WriteProfileFile(const std::string &path, const ProfileFile &f) {
    std::string text = ProfileFileToJson(f);
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out << text;
    out.close();
    if (!out) throw std::runtime_error(path + ": write failed");
}

ProfileFile ReadProfileFile(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open profile file");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ProfileFileFromJson(ss.str(), path);
}

FittedProfileParams LoadFittedProfile(const std::string &path) {
    return ReadProfileFile(path).Params();
}

}  // namespace dms
