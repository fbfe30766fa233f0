// The one command-line convention of the bench programs (bench/bench_*.cpp), the apps' (CLI11):
//  - named options take their value as `--name value` or `--name=value`; lists are
//    comma-separated (`--methods=dms,jb`); `--set name=value` is repeatable;
//  - `--csv FILE` is where a program writes its table, `--threads N` (alias `--nthreads`, as
//    dms_render) its worker threads;
//  - positional arguments only for a program's input files (a scene, a mesh directory), plus
//    the legacy positional CSV path of bench_embree that scripts/bench.py passes;
//  - `--help` prints the options; a wrong argument prints an error and exits 1.
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace dms_bench {

/// Parses argv into `app`. Returns -1 to go on, else the exit code (0 after --help, 1 on a bad
/// argument, with the message on stderr).
inline int ParseCommandLine(CLI::App &app, int argc, char **argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp &) {
        std::printf("%s", app.help().c_str());
        return 0;
    } catch (const CLI::ParseError &e) {
        std::fprintf(stderr, "%s: error: %s\nRun with --help for the options.\n",
                     app.get_name().c_str(), e.what());
        return 1;
    }
    return -1;
}

/// `--threads N` (alias `--nthreads`).
inline CLI::Option *AddThreadsOption(CLI::App &app, int *threads) {
    return app.add_option("--threads,--nthreads", *threads, "worker threads (0: all cores)")
        ->capture_default_str();
}

/// `--csv FILE`.
inline CLI::Option *AddCsvOption(CLI::App &app, std::string *csv) {
    return app.add_option("--csv", *csv, "CSV file to write")->capture_default_str();
}

/// A comma-separated list (`--methods=dms,jb`): one value per occurrence, so that a positional
/// argument after it stays positional; given, it replaces the default.
template <typename T>
CLI::Option *AddListOption(CLI::App &app, const std::string &name, std::vector<T> *values,
                           const std::string &help) {
    return app.add_option(name, *values, help)
        ->delimiter(',')
        ->allow_extra_args(false)
        ->capture_default_str();
}

/// `--set name=value` (repeatable), split at the first '='.
inline CLI::Option *AddSetOption(CLI::App &app,
                                 std::vector<std::pair<std::string, std::string>> *sets) {
    return app
        .add_option_function<std::vector<std::string>>(
            "--set",
            [sets](const std::vector<std::string> &kvs) {
                for (const std::string &kv : kvs) {
                    const size_t eq = kv.find('=');
                    if (eq == std::string::npos || eq == 0)
                        throw CLI::ValidationError("--set", "needs name=value, got '" + kv + "'");
                    sets->emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
                }
            },
            "override an integrator parameter, name=value (repeatable)")
        ->allow_extra_args(false)
        ->take_all();
}

}  // namespace dms_bench
