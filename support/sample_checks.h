// Checks of a set of surface samples with CGAL, for the tests (test-only: not part of libdms's
// API). The Poisson-disk property (pairs of one object closer than a distance, CGAL Kd_tree with
// Fuzzy_sphere range queries) and coverage (distance from query points to the nearest sample,
// CGAL Orthogonal_k_neighbor_search). O(N log N).
#pragma once

#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <span>
#include <tuple>
#include <vector>

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <dms/sampling/surface_samples.h>

namespace dms::test {

/// Result of VerifyPoissonDisk.
struct PoissonDiskCheck {
    double minDistance = 0;  ///< smallest distance between two samples of one object
    int64_t violations = 0;  ///< pairs of one object closer than minAllowed
    double areaSum = 0;      ///< sum of A_j over all samples
};

namespace sample_checks_detail {
using Kernel = CGAL::Simple_cartesian<double>;
using Point3 = Kernel::Point_3;
}  // namespace sample_checks_detail

/// Counts the sample pairs of one object closer than `minAllowed`, and the smallest distance
/// between two samples of one object.
inline PoissonDiskCheck VerifyPoissonDisk(const SurfaceSampleSet &set, float minAllowed) {
    using namespace sample_checks_detail;
    // Each point carries its index into set.samples.
    using Entry = std::tuple<Point3, uint32_t>;
    using Traits = CGAL::Search_traits_adapter<Entry, CGAL::Nth_of_tuple_property_map<0, Entry>,
                                               CGAL::Search_traits_3<Kernel>>;
    using Tree = CGAL::Kd_tree<Traits>;
    using Sphere = CGAL::Fuzzy_sphere<Traits>;
    using Knn = CGAL::Orthogonal_k_neighbor_search<Traits>;

    PoissonDiskCheck check;
    for (const SurfaceSample &s : set.samples) check.areaSum += s.area;
    check.minDistance = std::numeric_limits<double>::infinity();
    if (set.samples.size() < 2) return check;
    std::vector<Entry> entries;
    entries.reserve(set.samples.size());
    for (uint32_t i = 0; i < set.samples.size(); ++i) {
        const Vec3f p = set.samples[i].p;
        entries.emplace_back(Point3(p.x, p.y, p.z), i);
    }
    Tree tree(entries.begin(), entries.end());
    tree.build();
    Knn::Distance dist;
    std::vector<Entry> found;
    for (const Entry &e : entries) {
        const uint32_t i = std::get<1>(e);
        const uint32_t object = set.samples[i].object;
        found.clear();
        tree.search(std::back_inserter(found), Sphere(std::get<0>(e), double(minAllowed), 0.0));
        for (const Entry &f : found)
            if (std::get<1>(f) > i && set.samples[std::get<1>(f)].object == object) ++check.violations;
        // Nearest other sample of the same object (a few neighbours suffice for the minimum).
        Knn knn(tree, std::get<0>(e), 8, 0, true, dist);
        for (const auto &[f, d2] : knn)
            if (std::get<1>(f) != i && set.samples[std::get<1>(f)].object == object)
                check.minDistance = std::min(check.minDistance, std::sqrt(d2));
    }
    return check;
}

/// For every query point, the distance to the nearest sample of object `object`; +infinity if
/// the object has no samples.
inline std::vector<float> NearestSampleDistances(const SurfaceSampleSet &set, uint32_t object,
                                                 std::span<const Vec3f> queries) {
    using namespace sample_checks_detail;
    using Knn = CGAL::Orthogonal_k_neighbor_search<CGAL::Search_traits_3<Kernel>>;
    std::vector<float> out(queries.size(), std::numeric_limits<float>::infinity());
    if (object >= set.objects.size() || set.objects[object].count == 0) return out;
    std::vector<Point3> pts;
    for (const SurfaceSample &s : set.ObjectSamples(object)) pts.emplace_back(s.p.x, s.p.y, s.p.z);
    Knn::Tree tree(pts.begin(), pts.end());
    tree.build();
    for (size_t i = 0; i < queries.size(); ++i) {
        Knn knn(tree, Point3(queries[i].x, queries[i].y, queries[i].z), 1);
        out[i] = float(std::sqrt(knn.begin()->second));
    }
    return out;
}

}  // namespace dms::test
