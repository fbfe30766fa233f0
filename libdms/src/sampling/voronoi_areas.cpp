// Exact restricted Voronoi areas (voronoi_areas.h).
#include "sampling/voronoi_areas.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <dms/util/random.h>

namespace dms::detail {
namespace {

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double Dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double Length2(V3 a) { return Dot(a, a); }
V3 ToV3(Vec3f p) { return {p.x, p.y, p.z}; }

constexpr int kNoLabel = -1;

/// Uniform grid over the points (cells of size `cell`), as sorted (key, point) pairs.
class PointGrid {
  public:
    PointGrid(std::span<const V3> pts, double cell) : pts_(pts), cell_(cell) {
        origin_ = pts.empty() ? V3{} : pts[0];
        for (const V3 &p : pts) {
            origin_.x = std::min(origin_.x, p.x);
            origin_.y = std::min(origin_.y, p.y);
            origin_.z = std::min(origin_.z, p.z);
        }
        // One cell of margin so that query cells of points slightly outside stay valid.
        origin_ = origin_ - V3{cell, cell, cell} * 2;
        entries_.resize(pts.size());
        for (uint32_t i = 0; i < pts.size(); ++i) entries_[i] = {Key(Coord(pts[i])), i};
        std::sort(entries_.begin(), entries_.end());
        // Open-addressing table: cell key -> [begin, end) in entries_.
        size_t cap = 16;
        while (cap < 2 * entries_.size()) cap *= 2;
        mask_ = cap - 1;
        slots_.assign(cap, Slot{});
        for (size_t i = 0; i < entries_.size();) {
            size_t j = i;
            while (j < entries_.size() && entries_[j].first == entries_[i].first) ++j;
            size_t h = Hash(entries_[i].first) & mask_;
            while (slots_[h].end != 0) h = (h + 1) & mask_;
            slots_[h] = {entries_[i].first, uint32_t(i), uint32_t(j)};
            i = j;
        }
    }
    struct C3 {
        int64_t x, y, z;
    };
    C3 Coord(V3 p) const {
        auto c = [&](double v, double o) {
            double f = std::floor((v - o) / cell_);
            if (!(f >= 0)) f = 0;  // also NaN
            return int64_t(std::min(f, double((int64_t(1) << 20) - 1)));
        };
        return {c(p.x, origin_.x), c(p.y, origin_.y), c(p.z, origin_.z)};
    }
    static uint64_t Key(C3 c) { return (uint64_t(c.x) << 42) | (uint64_t(c.y) << 21) | uint64_t(c.z); }
    /// Appends the points of the cells within +-k cells of p's cell; the result is complete for
    /// the ball of radius k * cell around p.
    void Gather(V3 p, int k, std::vector<uint32_t> *out) const {
        const C3 c = Coord(p);
        for (int64_t dz = -k; dz <= k; ++dz)
            for (int64_t dy = -k; dy <= k; ++dy)
                for (int64_t dx = -k; dx <= k; ++dx) {
                    C3 q{c.x + dx, c.y + dy, c.z + dz};
                    if (q.x < 0 || q.y < 0 || q.z < 0) continue;
                    const uint64_t key = Key(q);
                    for (size_t h = Hash(key) & mask_; slots_[h].end != 0; h = (h + 1) & mask_) {
                        if (slots_[h].key != key) continue;
                        for (uint32_t e = slots_[h].begin; e < slots_[h].end; ++e)
                            out->push_back(entries_[e].second);
                        break;
                    }
                }
    }
    double Cell() const { return cell_; }

  private:
    struct Slot {
        uint64_t key = 0;
        uint32_t begin = 0, end = 0;  ///< end == 0: empty (a used slot has end >= 1)
    };
    static uint64_t Hash(uint64_t x) { return MixBits(x); }
    std::span<const V3> pts_;
    double cell_;
    V3 origin_;
    std::vector<std::pair<uint64_t, uint32_t>> entries_;
    std::vector<Slot> slots_;
    size_t mask_ = 0;
};

struct Poly {
    std::vector<V3> v;
    std::vector<int> label;  ///< label[i]: the point whose bisector holds edge v[i] -> v[i+1]
    std::vector<V3> tv;
    std::vector<int> tl;
};

struct Scratch {
    Poly poly;
    std::vector<uint32_t> gathered;
    std::vector<std::pair<double, uint32_t>> sorted;
    std::vector<uint32_t> queue;
    std::vector<std::pair<uint32_t, double>> pieces;
};

double PolyArea(const std::vector<V3> &v) {
    if (v.size() < 3) return 0;
    V3 s{};
    for (size_t i = 1; i + 1 < v.size(); ++i) s = s + Cross(v[i] - v[0], v[i + 1] - v[0]);
    return 0.5 * std::sqrt(Length2(s));
}

/// Keeps the part of the polygon with |y - s|^2 <= |y - q|^2 (label q for the new edge).
void ClipByBisector(Poly &p, V3 s, V3 q, int label) {
    const V3 n = q - s;
    const double c = 0.5 * (Length2(q) - Length2(s));
    const size_t m = p.v.size();
    p.tv.clear();
    p.tl.clear();
    for (size_t i = 0; i < m; ++i) {
        const V3 a = p.v[i], b = p.v[(i + 1) % m];
        const double fa = Dot(n, a) - c, fb = Dot(n, b) - c;
        const bool ina = fa <= 0, inb = fb <= 0;
        if (ina) {
            p.tv.push_back(a);
            p.tl.push_back(p.label[i]);
        }
        if (ina != inb) {
            const double t = fa / (fa - fb);
            p.tv.push_back(a + (b - a) * t);
            p.tl.push_back(ina ? label : p.label[i]);
        }
    }
    std::swap(p.v, p.tv);
    std::swap(p.label, p.tl);
}

double MaxDistance2(const Poly &p, V3 s) {
    double m = 0;
    for (const V3 &v : p.v) m = std::max(m, Length2(v - s));
    return m;
}

class VoronoiClipper {
  public:
    VoronoiClipper(std::span<const V3> pts, double radius)
        : pts_(pts), grid_(pts, 3 * radius), complete_(3 * radius) {
        // Sorted neighbour lists, complete within 3r (the +-1 cell block): the cells of a
        // maximal Poisson-disk set reach slightly beyond r (the covering radius is r plus the
        // gaps between candidates), so the security radius 2 max|v - s| is nearly always inside.
        const size_t n = pts.size();
        std::vector<uint32_t> count(n + 1, 0);
        tbb::enumerable_thread_specific<std::vector<uint32_t>> tmp;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](auto r) {
            auto &g = tmp.local();
            for (size_t i = r.begin(); i < r.end(); ++i) {
                g.clear();
                grid_.Gather(pts[i], 1, &g);
                uint32_t c = 0;
                for (uint32_t j : g)
                    if (j != i && Length2(pts[j] - pts[i]) < complete_ * complete_) ++c;
                count[i + 1] = c;
            }
        });
        for (size_t i = 0; i < n; ++i) count[i + 1] += count[i];
        offsets_ = std::move(count);
        neighbours_.resize(offsets_[n]);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](auto r) {
            auto &g = tmp.local();
            std::vector<std::pair<double, uint32_t>> s;
            for (size_t i = r.begin(); i < r.end(); ++i) {
                g.clear();
                s.clear();
                grid_.Gather(pts[i], 1, &g);
                for (uint32_t j : g) {
                    const double d2 = Length2(pts[j] - pts[i]);
                    if (j != i && d2 < complete_ * complete_) s.emplace_back(d2, j);
                }
                std::sort(s.begin(), s.end());
                for (size_t k = 0; k < s.size(); ++k) neighbours_[offsets_[i] + k] = s[k].second;
            }
        });
    }

    /// Clips triangle (a, b, c) by the cell of point s into sc.poly; true if complete.
    void ClipCell(V3 a, V3 b, V3 c, uint32_t s, Scratch &sc) const {
        // Level 0: the precomputed list (complete within 3r); 1: +-2 cells (6r); 2: all points.
        for (int level = 0;; ++level) {
            Poly &p = sc.poly;
            p.v = {a, b, c};
            p.label = {kNoLabel, kNoLabel, kNoLabel};
            const V3 ps = pts_[s];
            double completeRadius = 0;
            bool done = false;
            auto run = [&](auto begin, auto end) {
                for (auto it = begin; it != end; ++it) {
                    const uint32_t q = *it;
                    const double d2 = Length2(pts_[q] - ps);
                    // Security radius: q clips only if |q - s| < 2 max |v - s|.
                    if (d2 >= 4 * MaxDistance2(p, ps)) {
                        done = true;
                        return;
                    }
                    ClipByBisector(p, ps, pts_[q], int(q));
                    if (p.v.empty()) {
                        done = true;
                        return;
                    }
                }
            };
            if (level == 0) {
                run(neighbours_.begin() + offsets_[s], neighbours_.begin() + offsets_[s + 1]);
                completeRadius = complete_;
            } else {
                sc.gathered.clear();
                if (level == 1) {
                    grid_.Gather(ps, 2, &sc.gathered);
                    completeRadius = 2 * grid_.Cell();
                } else {
                    for (uint32_t j = 0; j < pts_.size(); ++j) sc.gathered.push_back(j);
                    completeRadius = std::numeric_limits<double>::infinity();
                }
                sc.sorted.clear();
                for (uint32_t j : sc.gathered) {
                    const double d2 = Length2(pts_[j] - ps);
                    if (j != s && d2 < completeRadius * completeRadius) sc.sorted.emplace_back(d2, j);
                }
                std::sort(sc.sorted.begin(), sc.sorted.end());
                sc.gathered.clear();
                for (auto &e : sc.sorted) sc.gathered.push_back(e.second);
                run(sc.gathered.begin(), sc.gathered.end());
            }
            if (done || p.v.empty() || 4 * MaxDistance2(p, ps) <= completeRadius * completeRadius ||
                level == 2)
                return;
        }
    }

    /// Nearest point to x (exact); ~0u if x is not finite.
    uint32_t Nearest(V3 x, Scratch &sc) const {
        for (int k = 1;; k *= 2) {
            sc.gathered.clear();
            const bool all = double(2 * k + 1) * (2 * k + 1) * (2 * k + 1) > double(pts_.size());
            if (all)
                for (uint32_t j = 0; j < pts_.size(); ++j) sc.gathered.push_back(j);
            else
                grid_.Gather(x, k, &sc.gathered);
            double best = std::numeric_limits<double>::infinity();
            uint32_t who = ~0u;
            for (uint32_t j : sc.gathered) {
                const double d2 = Length2(pts_[j] - x);
                if (d2 < best || (d2 == best && j < who)) {
                    best = d2;
                    who = j;
                }
            }
            const double complete = k * grid_.Cell();
            if (all || (who != ~0u && best <= complete * complete)) return who;  // ~0u: x not finite
        }
    }

    /// The pieces (point, area) of the cells meeting triangle (a, b, c), appended to sc.pieces.
    void Triangle(V3 a, V3 b, V3 c, Scratch &sc) const {
        const double total = 0.5 * std::sqrt(Length2(Cross(b - a, c - a)));
        if (!(total > 0)) return;
        const double edgeEps2 = 1e-24 * std::max({Length2(b - a), Length2(c - b), Length2(a - c)});
        const uint32_t seed = Nearest((a + b + c) * (1.0 / 3), sc);
        if (seed == ~0u) return;
        sc.queue.assign(1, seed);
        for (size_t qi = 0; qi < sc.queue.size(); ++qi) {
            const uint32_t s = sc.queue[qi];
            ClipCell(a, b, c, s, sc);
            const Poly &p = sc.poly;
            const double area = PolyArea(p.v);
            if (!(area > 0)) continue;
            sc.pieces.emplace_back(s, area);
            const size_t m = p.v.size();
            for (size_t i = 0; i < m; ++i) {
                const int l = p.label[i];
                if (l == kNoLabel) continue;
                if (Length2(p.v[(i + 1) % m] - p.v[i]) <= edgeEps2) continue;
                if (std::find(sc.queue.begin(), sc.queue.end(), uint32_t(l)) == sc.queue.end())
                    sc.queue.push_back(uint32_t(l));
            }
        }
    }

  private:
    std::span<const V3> pts_;
    PointGrid grid_;
    double complete_;
    std::vector<uint32_t> offsets_, neighbours_;
};

/// Sub-triangle `sub` (base-4 digits, most significant first, `levels` of them) of (a, b, c).
void SubTriangle(V3 &a, V3 &b, V3 &c, uint64_t sub, int levels) {
    for (int l = levels - 1; l >= 0; --l) {
        const int child = int((sub >> (2 * l)) & 3);
        const V3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, ca = (c + a) * 0.5;
        switch (child) {
            case 0: b = ab; c = ca; break;
            case 1: a = ab; c = bc; break;
            case 2: a = ca; b = bc; break;
            default: a = ab; b = bc; c = ca; break;
        }
    }
}

}  // namespace

std::vector<double> RestrictedVoronoiAreas(const TriangleMeshView &mesh, std::span<const Vec3f> points,
                                           float radius) {
    std::vector<double> area(points.size(), 0.0);
    if (points.empty()) return area;
    std::vector<V3> pts(points.size());
    for (size_t i = 0; i < points.size(); ++i) pts[i] = ToV3(points[i]);
    const VoronoiClipper clipper(pts, double(radius));
    // Work items: sub-triangles with edges <= 8r.
    const size_t nTri = mesh.indices.size() / 3;
    std::vector<uint64_t> first(nTri + 1, 0);
    std::vector<int> levels(nTri, 0);
    const double maxEdge2 = 64.0 * double(radius) * radius;
    for (size_t t = 0; t < nTri; ++t) {
        const V3 a = ToV3(mesh.positions[mesh.indices[3 * t]]), b = ToV3(mesh.positions[mesh.indices[3 * t + 1]]),
                 c = ToV3(mesh.positions[mesh.indices[3 * t + 2]]);
        double e2 = std::max({Length2(b - a), Length2(c - b), Length2(a - c)});
        int l = 0;
        while (e2 > maxEdge2 && l < 12) {
            e2 *= 0.25;
            ++l;
        }
        levels[t] = l;
        first[t + 1] = first[t] + (uint64_t(1) << (2 * l));
    }
    const uint64_t items = first[nTri];
    constexpr uint64_t kChunk = 64;
    const uint64_t nChunks = (items + kChunk - 1) / kChunk;
    std::vector<std::vector<std::pair<uint32_t, double>>> chunks(nChunks);
    tbb::enumerable_thread_specific<Scratch> scratch;
    tbb::parallel_for(tbb::blocked_range<uint64_t>(0, nChunks, 1), [&](auto r) {
        Scratch &sc = scratch.local();
        for (uint64_t ch = r.begin(); ch < r.end(); ++ch) {
            sc.pieces.clear();
            const uint64_t end = std::min(items, (ch + 1) * kChunk);
            size_t t = size_t(std::upper_bound(first.begin(), first.end(), ch * kChunk) - first.begin()) - 1;
            for (uint64_t it = ch * kChunk; it < end; ++it) {
                while (it >= first[t + 1]) ++t;
                V3 a = ToV3(mesh.positions[mesh.indices[3 * t]]), b = ToV3(mesh.positions[mesh.indices[3 * t + 1]]),
                   c = ToV3(mesh.positions[mesh.indices[3 * t + 2]]);
                SubTriangle(a, b, c, it - first[t], levels[t]);
                clipper.Triangle(a, b, c, sc);
            }
            chunks[ch] = sc.pieces;
        }
    });
    for (const auto &ch : chunks)
        for (const auto &[s, a] : ch) area[s] += a;
    return area;
}

}  // namespace dms::detail
