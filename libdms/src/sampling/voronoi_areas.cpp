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
#include <tbb/parallel_sort.h>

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
constexpr uint32_t kNone = ~0u;

/// Uniform grid over the points (cells of size `cell`): the points sorted by cell (positions in
/// that order are the clipper's point ids), cells in a hash table (key -> range of positions).
class PointGrid {
  public:
    PointGrid(std::span<const V3> pts, double cell) : cell_(cell) {
        origin_ = pts.empty() ? V3{} : pts[0];
        for (const V3 &p : pts) {
            origin_.x = std::min(origin_.x, p.x);
            origin_.y = std::min(origin_.y, p.y);
            origin_.z = std::min(origin_.z, p.z);
        }
        // Two cells of margin so that query cells of points slightly outside stay valid.
        origin_ = origin_ - V3{cell, cell, cell} * 2;
        std::vector<std::pair<uint64_t, uint32_t>> entries(pts.size());
        tbb::parallel_for(tbb::blocked_range<size_t>(0, pts.size(), 1 << 14), [&](auto r) {
            for (size_t i = r.begin(); i < r.end(); ++i) entries[i] = {Key(Coord(pts[i])), uint32_t(i)};
        });
        tbb::parallel_sort(entries.begin(), entries.end());  // (key, index): a total order
        order_.resize(entries.size());
        for (size_t i = 0; i < entries.size(); ++i) order_[i] = entries[i].second;
        for (size_t i = 0; i < entries.size();) {
            size_t j = i;
            while (j < entries.size() && entries[j].first == entries[i].first) ++j;
            cells_.push_back({entries[i].first, uint32_t(i), uint32_t(j)});
            i = j;
        }
        // Open-addressing table: cell key -> index in cells_.
        size_t cap = 16;
        while (cap < 2 * cells_.size()) cap *= 2;
        mask_ = cap - 1;
        slots_.assign(cap, kNone);
        for (uint32_t c = 0; c < cells_.size(); ++c) {
            size_t h = Hash(cells_[c].key) & mask_;
            while (slots_[h] != kNone) h = (h + 1) & mask_;
            slots_[h] = c;
        }
    }
    struct C3 {
        int64_t x, y, z;
    };
    struct Cell {
        uint64_t key;
        uint32_t begin, end;  ///< range of positions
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
    static C3 Unkey(uint64_t k) {
        const uint64_t m = (uint64_t(1) << 21) - 1;
        return {int64_t(k >> 42), int64_t((k >> 21) & m), int64_t(k & m)};
    }
    /// Index in Cells() of the cell at c, or kNone.
    uint32_t Find(C3 c) const {
        if (c.x < 0 || c.y < 0 || c.z < 0) return kNone;
        const uint64_t key = Key(c);
        for (size_t h = Hash(key) & mask_; slots_[h] != kNone; h = (h + 1) & mask_)
            if (cells_[slots_[h]].key == key) return slots_[h];
        return kNone;
    }
    /// Appends the positions of the points of the cells within +-k cells of p's cell; the result
    /// is complete for the ball of radius k * cell around p.
    void Gather(V3 p, int k, std::vector<uint32_t> *out) const {
        const C3 c = Coord(p);
        for (int64_t dz = -k; dz <= k; ++dz)
            for (int64_t dy = -k; dy <= k; ++dy)
                for (int64_t dx = -k; dx <= k; ++dx) {
                    const uint32_t ci = Find({c.x + dx, c.y + dy, c.z + dz});
                    if (ci == kNone) continue;
                    for (uint32_t e = cells_[ci].begin; e < cells_[ci].end; ++e) out->push_back(e);
                }
    }
    double CellSize() const { return cell_; }
    const std::vector<Cell> &Cells() const { return cells_; }
    /// Order()[position] = the index of that point in the input.
    const std::vector<uint32_t> &Order() const { return order_; }

  private:
    static uint64_t Hash(uint64_t x) { return MixBits(x); }
    double cell_;
    V3 origin_;
    std::vector<uint32_t> order_;
    std::vector<Cell> cells_;  ///< non-empty cells in key order
    std::vector<uint32_t> slots_;
    size_t mask_ = 0;
};

/// A vertex of a polygon in a triangle's plane, in coordinates relative to the projection of the
/// sample whose cell is being clipped; `label` is the point whose bisector holds the edge from
/// this vertex to the next (kNoLabel: an edge of the triangle).
struct PV {
    double u, v;
    int label;
};

struct Scratch {
    std::vector<PV> poly, tmp;
    std::vector<double> f;
    std::vector<uint32_t> gathered;
    std::vector<std::pair<double, uint32_t>> sorted;
    std::vector<uint32_t> queue;
    std::vector<std::pair<uint32_t, double>> pieces;
};

/// An orthonormal frame of a triangle's plane: origin o (its first vertex), axes e1, e2, normal n.
struct Frame {
    V3 o, e1, e2, n;
    double tri[3][2];  ///< the triangle's vertices in (e1, e2) coordinates
};

double PolyArea(const std::vector<PV> &p) {
    const size_t m = p.size();
    if (m < 3) return 0;
    double s = 0;
    for (size_t i = 0; i < m; ++i) {
        const PV &a = p[i], &b = p[i + 1 == m ? 0 : i + 1];
        s += a.u * b.v - a.v * b.u;
    }
    return 0.5 * std::abs(s);
}

double MaxRadius2(const std::vector<PV> &p) {
    double m = 0;
    for (const PV &v : p) m = std::max(m, v.u * v.u + v.v * v.v);
    return m;
}

/// Keeps the part of the polygon with du * u + dv * v <= w (label `label` for the new edge).
/// Returns true if the polygon changed.
bool ClipHalfPlane(Scratch &sc, double du, double dv, double w, int label) {
    std::vector<PV> &p = sc.poly;
    const size_t m = p.size();
    sc.f.resize(m);
    bool anyOut = false, anyIn = false;
    for (size_t i = 0; i < m; ++i) {
        const double fi = du * p[i].u + dv * p[i].v - w;
        sc.f[i] = fi;
        if (fi <= 0) anyIn = true;
        else anyOut = true;
    }
    if (!anyOut) return false;
    if (!anyIn) {
        p.clear();
        return true;
    }
    std::vector<PV> &t = sc.tmp;
    t.clear();
    for (size_t i = 0; i < m; ++i) {
        const size_t j = i + 1 == m ? 0 : i + 1;
        const PV a = p[i], b = p[j];
        const double fa = sc.f[i], fb = sc.f[j];
        const bool ina = fa <= 0, inb = fb <= 0;
        if (ina) t.push_back(a);
        if (ina != inb) {
            const double s = fa / (fa - fb);
            t.push_back({a.u + (b.u - a.u) * s, a.v + (b.v - a.v) * s, ina ? label : a.label});
        }
    }
    std::swap(p, t);
    return true;
}

class VoronoiClipper {
  public:
    /// Point ids are positions in the grid order (Order() maps them to the input's indices).
    VoronoiClipper(std::span<const V3> input, double radius) : grid_(input, 3 * radius), complete_(3 * radius) {
        const size_t n = input.size();
        pts_.resize(n);
        for (size_t e = 0; e < n; ++e) pts_[e] = input[grid_.Order()[e]];
        // Sorted neighbour lists, complete within 3r (the +-1 cell block): the cells of a
        // maximal Poisson-disk set reach slightly beyond r (the covering radius is r plus the
        // gaps between candidates), so the security radius 2 max|v - s| is nearly always inside.
        // Built per grid cell (the 27 cell ranges are looked up once for all its points) in fixed
        // chunks of cells whose lists are concatenated in order.
        const auto &cells = grid_.Cells();
        const double c2 = complete_ * complete_;
        constexpr size_t kCellsPerChunk = 128;
        const size_t nChunks = (cells.size() + kCellsPerChunk - 1) / kCellsPerChunk;
        std::vector<std::vector<uint32_t>> lists(nChunks);
        std::vector<uint32_t> count(n + 1, 0);
        tbb::enumerable_thread_specific<std::vector<std::pair<double, uint32_t>>> tmp;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nChunks, 1), [&](auto r) {
            auto &s = tmp.local();
            for (size_t ch = r.begin(); ch < r.end(); ++ch) {
                std::vector<uint32_t> &out = lists[ch];
                for (size_t ci = ch * kCellsPerChunk; ci < std::min(cells.size(), (ch + 1) * kCellsPerChunk); ++ci) {
                    const PointGrid::C3 c = PointGrid::Unkey(cells[ci].key);
                    std::pair<uint32_t, uint32_t> rg[27];
                    int nr = 0;
                    for (int64_t dz = -1; dz <= 1; ++dz)
                        for (int64_t dy = -1; dy <= 1; ++dy)
                            for (int64_t dx = -1; dx <= 1; ++dx) {
                                const uint32_t nc = grid_.Find({c.x + dx, c.y + dy, c.z + dz});
                                if (nc != kNone) rg[nr++] = {cells[nc].begin, cells[nc].end};
                            }
                    for (uint32_t i = cells[ci].begin; i < cells[ci].end; ++i) {
                        const V3 p = pts_[i];
                        s.clear();
                        for (int q = 0; q < nr; ++q)
                            for (uint32_t j = rg[q].first; j < rg[q].second; ++j) {
                                const double d2 = Length2(pts_[j] - p);
                                if (d2 < c2 && j != i) s.emplace_back(d2, j);
                            }
                        std::sort(s.begin(), s.end());
                        for (const auto &e : s) out.push_back(e.second);
                        count[i + 1] = uint32_t(s.size());
                    }
                }
            }
        });
        for (size_t i = 0; i < n; ++i) count[i + 1] += count[i];
        offsets_ = std::move(count);
        neighbours_.resize(offsets_[n]);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nChunks, 1), [&](auto r) {
            for (size_t ch = r.begin(); ch < r.end(); ++ch)
                std::copy(lists[ch].begin(), lists[ch].end(),
                          neighbours_.begin() + offsets_[cells[ch * kCellsPerChunk].begin]);
        });
    }

    const std::vector<uint32_t> &Order() const { return grid_.Order(); }
    size_t Size() const { return pts_.size(); }

    /// Clips the triangle of frame `fr` by the cell of point s into sc.poly (coordinates relative
    /// to the projection of s).
    void ClipCell(const Frame &fr, uint32_t s, Scratch &sc) const {
        const V3 ps = pts_[s];
        const V3 rel = ps - fr.o;
        const double su = Dot(rel, fr.e1), sv = Dot(rel, fr.e2), sh = Dot(rel, fr.n);
        const double h2 = sh * sh;
        // Level 0: the precomputed list (complete within 3r); 1: +-2 cells (6r); 2: all points.
        for (int level = 0;; ++level) {
            std::vector<PV> &p = sc.poly;
            p.assign({{fr.tri[0][0] - su, fr.tri[0][1] - sv, kNoLabel},
                      {fr.tri[1][0] - su, fr.tri[1][1] - sv, kNoLabel},
                      {fr.tri[2][0] - su, fr.tri[2][1] - sv, kNoLabel}});
            double max2 = MaxRadius2(p) + h2;  // max |v - s|^2 over the polygon
            bool done = false;
            // With y - s = U e1 + V e2 - sh n for a polygon point (U, V) and d = q - s, y is on
            // s's side of the bisector iff d . (y - s) <= |d|^2 / 2.
            auto run = [&](const uint32_t *begin, const uint32_t *end) {
                for (const uint32_t *it = begin; it != end; ++it) {
                    const uint32_t q = *it;
                    const V3 d = pts_[q] - ps;
                    const double d2 = Length2(d);
                    // Security radius: q clips only if |q - s| < 2 max |v - s|.
                    if (d2 >= 4 * max2) {
                        done = true;
                        return;
                    }
                    const double du = Dot(d, fr.e1), dv = Dot(d, fr.e2), dh = Dot(d, fr.n);
                    if (ClipHalfPlane(sc, du, dv, 0.5 * d2 + dh * sh, int(q))) {
                        if (p.empty()) {
                            done = true;
                            return;
                        }
                        max2 = MaxRadius2(p) + h2;
                    }
                }
            };
            double completeRadius = 0;
            if (level == 0) {
                run(neighbours_.data() + offsets_[s], neighbours_.data() + offsets_[s + 1]);
                completeRadius = complete_;
            } else {
                sc.gathered.clear();
                if (level == 1) {
                    grid_.Gather(ps, 2, &sc.gathered);
                    completeRadius = 2 * grid_.CellSize();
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
                run(sc.gathered.data(), sc.gathered.data() + sc.gathered.size());
            }
            if (done || p.empty() || 4 * max2 <= completeRadius * completeRadius || level == 2) return;
        }
    }

    /// Nearest point to x (exact; ties: lower index); kNone if x is not finite.
    uint32_t Nearest(V3 x, Scratch &sc) const {
        for (int k = 1;; k *= 2) {
            sc.gathered.clear();
            const bool all = double(2 * k + 1) * (2 * k + 1) * (2 * k + 1) > double(pts_.size());
            if (all)
                for (uint32_t j = 0; j < pts_.size(); ++j) sc.gathered.push_back(j);
            else
                grid_.Gather(x, k, &sc.gathered);
            double best = std::numeric_limits<double>::infinity();
            uint32_t who = kNone;
            for (uint32_t j : sc.gathered) {
                const double d2 = Length2(pts_[j] - x);
                if (d2 < best || (d2 == best && j < who)) {
                    best = d2;
                    who = j;
                }
            }
            const double complete = k * grid_.CellSize();
            if (all || (who != kNone && best <= complete * complete)) return who;  // kNone: x not finite
        }
    }

    /// Nearest(x), found by a greedy walk over the neighbour lists from `start` when that is
    /// certain: a walk that ends at s with |s - x| < 3r / 2 has found the nearest point, because
    /// any point nearer to x than s lies within 3r of s, in s's list. Else the grid search.
    uint32_t NearestFrom(V3 x, uint32_t start, Scratch &sc) const {
        if (start != kNone) {
            uint32_t s = start;
            double d = Length2(pts_[s] - x);
            for (int step = 0; step < 8 && d == d; ++step) {
                uint32_t best = s;
                double bd = d;
                for (uint32_t k = offsets_[s]; k < offsets_[s + 1]; ++k) {
                    const uint32_t q = neighbours_[k];
                    const double dq = Length2(pts_[q] - x);
                    if (dq < bd || (dq == bd && q < best)) {
                        bd = dq;
                        best = q;
                    }
                }
                if (best == s) {
                    if (4 * d < complete_ * complete_) return s;
                    break;
                }
                s = best;
                d = bd;
            }
        }
        return Nearest(x, sc);
    }

    /// The pieces (point, area) of the cells meeting triangle (a, b, c), appended to sc.pieces.
    /// The walk starts from `hint` (a point lying on the triangle, or kNone), whose cell is then
    /// used as is (it meets the triangle: it holds the point), else from `start` (a point near the
    /// triangle, or kNone) to the point nearest to the centroid, whose cell holds it. Should the
    /// hint's piece be empty (degenerate), the pieces do not add up to the triangle and it is
    /// redone from the nearest point. Returns the seed used (or `start`).
    uint32_t Triangle(V3 a, V3 b, V3 c, uint32_t hint, uint32_t start, Scratch &sc) const {
        const V3 nrm = Cross(b - a, c - a);
        const double n2 = Length2(nrm);
        const double total = 0.5 * std::sqrt(n2);
        if (!(total > 0)) return start;
        const double ab2 = Length2(b - a);
        if (!(ab2 > 0)) return start;
        Frame fr;
        fr.o = a;
        fr.n = nrm * (1 / std::sqrt(n2));
        fr.e1 = (b - a) * (1 / std::sqrt(ab2));
        fr.e2 = Cross(fr.n, fr.e1);
        fr.tri[0][0] = fr.tri[0][1] = 0;
        fr.tri[1][0] = std::sqrt(ab2);
        fr.tri[1][1] = 0;
        fr.tri[2][0] = Dot(c - a, fr.e1);
        fr.tri[2][1] = Dot(c - a, fr.e2);
        const double edgeEps2 = 1e-24 * std::max({ab2, Length2(c - b), Length2(a - c)});
        const V3 centroid = (a + b + c) * (1.0 / 3);
        uint32_t seed = hint != kNone ? hint : NearestFrom(centroid, start, sc);
        if (seed == kNone) return start;
        const size_t firstPiece = sc.pieces.size();
        for (;;) {
            double sum = 0;
            sc.queue.assign(1, seed);
            for (size_t qi = 0; qi < sc.queue.size(); ++qi) {
                const uint32_t s = sc.queue[qi];
                ClipCell(fr, s, sc);
                const std::vector<PV> &p = sc.poly;
                const double area = PolyArea(p);
                if (!(area > 0)) continue;
                sc.pieces.emplace_back(s, area);
                sum += area;
                const size_t m = p.size();
                for (size_t i = 0; i < m; ++i) {
                    const int l = p[i].label;
                    if (l == kNoLabel) continue;
                    const PV &nx = p[i + 1 == m ? 0 : i + 1];
                    const double eu = nx.u - p[i].u, ev = nx.v - p[i].v;
                    if (eu * eu + ev * ev <= edgeEps2) continue;
                    if (std::find(sc.queue.begin(), sc.queue.end(), uint32_t(l)) == sc.queue.end())
                        sc.queue.push_back(uint32_t(l));
                }
            }
            if (hint == kNone || std::abs(sum - total) <= 1e-9 * total) return seed;
            sc.pieces.resize(firstPiece);
            hint = kNone;
            seed = NearestFrom(centroid, seed, sc);
            if (seed == kNone) return start;
        }
    }

  private:
    PointGrid grid_;
    std::vector<V3> pts_;  ///< in grid order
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
                                           float radius, std::span<const uint32_t> pointTriangles) {
    std::vector<double> area(points.size(), 0.0);
    if (points.empty()) return area;
    std::vector<V3> pts(points.size());
    for (size_t i = 0; i < points.size(); ++i) pts[i] = ToV3(points[i]);
    const VoronoiClipper clipper(pts, double(radius));
    const size_t nTri = mesh.indices.size() / 3;
    // A point on each triangle (the lowest index), where the caller knows them: the start of the
    // walk to the triangle's seed.
    std::vector<uint32_t> onTriangle;
    const std::vector<uint32_t> &order = clipper.Order();
    if (pointTriangles.size() == points.size()) {
        onTriangle.assign(nTri, kNone);
        for (uint32_t e = uint32_t(points.size()); e-- > 0;)
            if (pointTriangles[order[e]] < nTri) onTriangle[pointTriangles[order[e]]] = e;
    }
    // Work items: sub-triangles with edges <= 8r.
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
    // Fixed chunks (independent of the thread count): the walk starts from the previous item's
    // seed inside a chunk, and the pieces are summed in chunk order.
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
            uint32_t previous = kNone;
            for (uint64_t it = ch * kChunk; it < end; ++it) {
                while (it >= first[t + 1]) ++t;
                V3 a = ToV3(mesh.positions[mesh.indices[3 * t]]), b = ToV3(mesh.positions[mesh.indices[3 * t + 1]]),
                   c = ToV3(mesh.positions[mesh.indices[3 * t + 2]]);
                SubTriangle(a, b, c, it - first[t], levels[t]);
                const uint32_t hint = levels[t] == 0 && !onTriangle.empty() ? onTriangle[t] : kNone;
                previous = clipper.Triangle(a, b, c, hint, previous, sc);
            }
            chunks[ch] = sc.pieces;
        }
    });
    for (const auto &ch : chunks)
        for (const auto &[s, a] : ch) area[order[s]] += a;
    return area;
}

}  // namespace dms::detail
