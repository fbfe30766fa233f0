// fit_args.h: small command-line helpers shared by `dms_fit fit` and `dms_fit invert`: option
// lookup ("--name value" or "--name=value"), strict number and r,g,b triple parsing. Errors are
// thrown as ArgError with a message meant for the user.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace dms::fit {

struct ArgError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Parsed "--key value" pairs. Flags (options without value) are listed in `flags` when parsing.
class ParsedArgs {
  public:
    /// Parses args. `valued`: option names taking a value; `flags`: names taking none (both
    /// without the leading "--"). Unknown options, positional arguments, missing values and
    /// repeated options throw ArgError.
    ParsedArgs(std::span<const std::string> args, const std::vector<std::string> &valued,
               const std::vector<std::string> &flags);
    bool Has(const std::string &name) const { return values.count(name) != 0; }
    /// The option's value, or nullopt.
    std::optional<std::string> Get(const std::string &name) const;
    /// Strict double (the whole string, finite). Throws ArgError naming the option.
    std::optional<double> GetDouble(const std::string &name) const;
    /// Strict int. Throws ArgError naming the option.
    std::optional<int> GetInt(const std::string &name) const;
    /// "r,g,b" (three finite numbers) or a single number used for all channels.
    std::optional<std::array<double, 3>> GetTriple(const std::string &name) const;

  private:
    std::map<std::string, std::string> values;
};

/// Strict double parse of a whole string; throws ArgError("<what>: ...") on failure.
double ParseDoubleStrict(const std::string &text, const std::string &what);

}  // namespace dms::fit
