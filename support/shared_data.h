// The public data (Stanford meshes, environment maps, pbrt-v4 scenes) that lives outside the
// repository, in the directory DMS_SHARED_DATA_DIR (a CMake cache variable whose default is the
// environment variable of the same name). Tests and benchmarks on it skip with a message when it
// is not set or lacks the file.
#pragma once

#include <filesystem>
#include <string>

#ifndef DMS_SHARED_DATA_DIR
#define DMS_SHARED_DATA_DIR ""
#endif

namespace dms_test {

/// The directory of the public data; empty if not configured.
inline std::filesystem::path SharedDataDir() { return std::filesystem::path(DMS_SHARED_DATA_DIR); }

/// The public-data path `relative` (e.g. "meshes/stanford_bunny.ply"), or an empty path if the
/// directory is not configured or the path does not exist there.
inline std::filesystem::path SharedData(const std::string &relative) {
    if (SharedDataDir().empty()) return {};
    std::filesystem::path p = SharedDataDir() / relative;
    return std::filesystem::exists(p) ? p : std::filesystem::path();
}

/// Why SharedData(relative) is empty, for a skip message.
inline std::string SharedDataMissing(const std::string &relative) {
    if (SharedDataDir().empty())
        return "public data not configured (set DMS_SHARED_DATA_DIR, in the environment or with "
               "cmake -DDMS_SHARED_DATA_DIR=...): skipped";
    return (SharedDataDir() / relative).string() + " not found: skipped";
}

}  // namespace dms_test
