// Poisson-disk surface samples (see dms/sampling/surface_samples.h for the algorithm and its guarantees).
#include <dms/sampling/surface_samples.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <CGAL/Point_set_3.h>
#include <CGAL/Point_set_3/IO.h>
#include <CGAL/Simple_cartesian.h>

#include <dms/multiple_scattering.h>
#include <dms/util/random.h>
#include <dms/util/timer.h>

#include "sampling/voronoi_areas.h"

namespace dms {
namespace {

// ---- counter-based random numbers ---------------------------------------------------------------

/// splitmix64 of x (one generator step from state x).
constexpr uint64_t Mix64(uint64_t x) { return SplitMix64(x); }

/// 64 random bits for candidate k of triangle t of object `object`.
constexpr uint64_t CandidateBits(uint64_t seed, uint32_t object, uint32_t t, uint32_t k) {
    uint64_t h = Mix64(seed ^ 0x5DEECE66Dull);
    h = Mix64(h ^ object);
    return Mix64(h ^ ((uint64_t(t) << 32) | k));
}

/// Uniform float in [0, 1) from 24 bits.
constexpr float Bits24ToFloat(uint64_t bits) { return float(bits & 0xFFFFFF) * 0x1p-24f; }

// ---- grid keys ----------------------------------------------------------------------------------

constexpr int kAxisBits = 18;            // cells per axis < 2^18
constexpr int kPriorityBits = 10;        // random priority inside a cell, below the Morton code
constexpr uint32_t kMaxCellsPerAxis = 1u << kAxisBits;
/// Neighbour cells are skipped only if their box is farther than the search radius by this
/// factor (squared distances): absorbs float rounding of the cell assignment.
constexpr float kBoxMargin = 1.0001f;

constexpr uint64_t SpreadBits3(uint64_t v) {  // insert two zero bits between the low 21 bits
    v &= 0x1FFFFF;
    v = (v | (v << 32)) & 0x1F00000000FFFFull;
    v = (v | (v << 16)) & 0x1F0000FF0000FFull;
    v = (v | (v << 8)) & 0x100F00F00F00F00Full;
    v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
    v = (v | (v << 2)) & 0x1249249249249249ull;
    return v;
}
constexpr uint64_t Morton3(uint32_t x, uint32_t y, uint32_t z) {
    return SpreadBits3(x) | (SpreadBits3(y) << 1) | (SpreadBits3(z) << 2);
}

struct Grid {
    Vec3f origin;
    float cellSize = 1;
    uint32_t dims[3] = {1, 1, 1};

    uint32_t Coord(float v, int axis) const {
        float c = std::floor((v - origin[axis]) / cellSize);
        c = std::clamp(c, 0.f, float(dims[axis] - 1));
        return uint32_t(c);
    }
};

struct Candidate {
    uint64_t key;  ///< Morton code of the cell << kPriorityBits | random priority
    uint32_t tri;
    Vec3f p;
};
static_assert(sizeof(Candidate) == 24);

bool CandidateLess(const Candidate &a, const Candidate &b) {
    if (a.key != b.key) return a.key < b.key;
    if (a.tri != b.tri) return a.tri < b.tri;
    for (int i = 0; i < 3; ++i) {
        uint32_t ua = std::bit_cast<uint32_t>(a.p[i]), ub = std::bit_cast<uint32_t>(b.p[i]);
        if (ua != ub) return ua < ub;
    }
    return false;
}

struct Cell {
    uint32_t begin = 0, end = 0;  ///< candidate range; accepted ones form the prefix
    uint32_t next = 0;            ///< first untried candidate
    uint32_t accepted = 0;        ///< number of accepted candidates (prefix length)
    uint32_t x = 0, y = 0, z = 0;
    int PhaseGroup() const { return int((x & 1) | ((y & 1) << 1) | ((z & 1) << 2)); }
};

struct TriangleRef {
    Vec3f p0, p1, p2;
};

TriangleRef Triangle(const TriangleMeshView &mesh, size_t t) {
    return {mesh.positions[mesh.indices[3 * t]], mesh.positions[mesh.indices[3 * t + 1]],
            mesh.positions[mesh.indices[3 * t + 2]]};
}

double TriangleArea(const TriangleRef &t) {
    Vec3f c = Cross(t.p1 - t.p0, t.p2 - t.p0);
    return 0.5 * std::sqrt(double(c.x) * c.x + double(c.y) * c.y + double(c.z) * c.z);
}

void CheckMesh(const TriangleMeshView &mesh) {
    if (mesh.indices.size() % 3 != 0)
        throw std::invalid_argument("TriangleMeshView: indices.size() is not a multiple of 3");
    if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
        throw std::invalid_argument("TriangleMeshView: normals.size() != positions.size()");
    for (uint32_t i : mesh.indices)
        if (i >= mesh.positions.size())
            throw std::invalid_argument("TriangleMeshView: vertex index out of range");
}

/// Unit normal at p on triangle t: interpolated shading normal (flipped to the geometric side) if
/// the mesh has normals and it is not degenerate, else the geometric normal.
Vec3f SampleNormal(const TriangleMeshView &mesh, uint32_t t, Vec3f p) {
    TriangleRef tr = Triangle(mesh, t);
    Vec3f e1 = tr.p1 - tr.p0, e2 = tr.p2 - tr.p0;
    Vec3f ng = Cross(e1, e2);
    float ngLen = Length(ng);
    Vec3f geometric = ngLen > 0 ? ng / ngLen : Vec3f(0, 0, 1);
    if (mesh.normals.empty()) return geometric;
    // Barycentric coordinates of p (Ericson, Real-Time Collision Detection 3.4).
    Vec3f v2 = p - tr.p0;
    float d00 = Dot(e1, e1), d01 = Dot(e1, e2), d11 = Dot(e2, e2);
    float d20 = Dot(v2, e1), d21 = Dot(v2, e2);
    float den = d00 * d11 - d01 * d01;
    if (!(den > 0)) return geometric;
    float b1 = std::clamp((d11 * d20 - d01 * d21) / den, 0.f, 1.f);
    float b2 = std::clamp((d00 * d21 - d01 * d20) / den, 0.f, 1.f - b1);
    float b0 = 1.f - b1 - b2;
    Vec3f ns = mesh.normals[mesh.indices[3 * t]] * b0 + mesh.normals[mesh.indices[3 * t + 1]] * b1 +
               mesh.normals[mesh.indices[3 * t + 2]] * b2;
    float len = Length(ns);
    if (!(len > 0) || !std::isfinite(len)) return geometric;
    ns = ns / len;
    return Dot(ns, geometric) < 0 ? -ns : ns;
}

// ---- the sampler, one object --------------------------------------------------------------------

class PoissonDiskSampler {
  public:
    PoissonDiskSampler(const TriangleMeshView &mesh, float radius, uint32_t object,
                       const SurfaceSamplerOptions &opt)
        : mesh_(mesh), r_(radius), object_(object), opt_(opt) {}

    std::vector<SurfaceSample> Run() {
        size_t nTri = mesh_.indices.size() / 3;
        if (nTri == 0) return {};
        SetupGrid();
        GenerateCandidates(nTri);
        if (cands_.empty()) return {};
        SortCandidates();
        BuildCells();
        FindNeighbours();
        ThrowDarts();
        return Emit();
    }

  private:
    void SetupGrid() {
        Bounds3f b = MeshBounds(mesh_);
        grid_.cellSize = 2 * r_;
        grid_.origin = b.pMin;
        for (int a = 0; a < 3; ++a) {
            double n = std::floor(double(b.pMax[a] - b.pMin[a]) / grid_.cellSize) + 1;
            if (!(n < kMaxCellsPerAxis)) {
                std::ostringstream msg;
                msg << "SampleMeshPoissonDisk: radius " << r_ << " is too small for an object of extent "
                    << (b.pMax[a] - b.pMin[a]) << " (more than " << kMaxCellsPerAxis / 2
                    << " radii along one axis)";
                throw std::invalid_argument(msg.str());
            }
            grid_.dims[a] = uint32_t(n);
        }
    }

    void GenerateCandidates(size_t nTri) {
        const double density = opt_.candidatesPerDisk / (M_PI * double(r_) * r_);
        std::vector<uint32_t> count(nTri + 1, 0);
        std::vector<double> area(nTri);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nTri, 4096), [&](auto range) {
            for (size_t t = range.begin(); t < range.end(); ++t) {
                area[t] = TriangleArea(Triangle(mesh_, t));
                float u = Bits24ToFloat(CandidateBits(opt_.seed, object_, uint32_t(t), ~0u));
                double m = std::floor(area[t] * density + u);
                if (!(m < 4e9)) throw std::invalid_argument("SampleMeshPoissonDisk: too many candidates");
                count[t] = uint32_t(m);
            }
        });
        // Exclusive prefix sum (serial: integers, cheap, deterministic).
        uint64_t total = 0;
        for (size_t t = 0; t < nTri; ++t) {
            uint32_t c = count[t];
            count[t] = uint32_t(total);
            total += c;
        }
        if (total >= (1ull << 32) - 1)
            throw std::invalid_argument("SampleMeshPoissonDisk: more than 2^32 candidates in one object");
        count[nTri] = uint32_t(total);
        double meshArea = 0;
        for (double a : area) meshArea += a;
        if (total == 0) {
            if (!(meshArea > 0)) return;
            // Tiny object: one candidate on its largest triangle.
            size_t best = std::max_element(area.begin(), area.end()) - area.begin();
            for (size_t t = best + 1; t <= nTri; ++t) count[t] = 1;
            total = 1;
        }
        cands_.resize(total);
        candidateArea_ = meshArea / double(total);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nTri, 1024), [&](auto range) {
            for (size_t t = range.begin(); t < range.end(); ++t) {
                TriangleRef tr = Triangle(mesh_, t);
                for (uint32_t k = 0; k < count[t + 1] - count[t]; ++k) {
                    uint64_t bits = CandidateBits(opt_.seed, object_, uint32_t(t), k);
                    float su = std::sqrt(Bits24ToFloat(bits >> 40));
                    float u2 = Bits24ToFloat(bits >> 16);
                    float b0 = 1 - su, b1 = u2 * su, b2 = 1 - b0 - b1;
                    Vec3f p = tr.p0 * b0 + tr.p1 * b1 + tr.p2 * b2;
                    uint64_t morton = Morton3(grid_.Coord(p.x, 0), grid_.Coord(p.y, 1), grid_.Coord(p.z, 2));
                    uint64_t prio = bits & ((1u << kPriorityBits) - 1);
                    cands_[count[t] + k] = Candidate{(morton << kPriorityBits) | prio, uint32_t(t), p};
                }
            }
        });
    }

    /// Sorts the candidates by (key, tri, position bits) (CandidateLess): a stable LSD radix
    /// sort of (key, generation index) packed in 64 bits when they fit (ties of the key, i.e. the
    /// same cell and priority, then in generation order, are re-sorted with CandidateLess), else
    /// a comparison sort. Same order for any thread count.
    void SortCandidates() {
        const size_t n = cands_.size();
        uint64_t maxKey = 0;
        for (const Candidate &c : cands_) maxKey |= c.key;
        const int keyBits = std::bit_width(maxKey);
        const int idxBits = std::bit_width(uint64_t(n - 1));
        if (keyBits + idxBits > 64) {
            tbb::parallel_sort(cands_.begin(), cands_.end(), CandidateLess);
            return;
        }
        std::vector<uint64_t> packed(n);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto range) {
            for (size_t i = range.begin(); i < range.end(); ++i) packed[i] = (cands_[i].key << idxBits) | i;
        });
        RadixSort(packed, idxBits, keyBits + idxBits);  // stable: ties stay in index order
        std::vector<Candidate> sorted(n);
        const uint64_t idxMask = (uint64_t(1) << idxBits) - 1;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto range) {
            for (size_t i = range.begin(); i < range.end(); ++i) sorted[i] = cands_[packed[i] & idxMask];
        });
        cands_ = std::move(sorted);
        // Equal keys (rare: same cell, same 10-bit priority) get CandidateLess's tie-break.
        for (size_t i = 0; i < n;) {
            size_t j = i + 1;
            while (j < n && cands_[j].key == cands_[i].key) ++j;
            if (j - i > 1) std::sort(cands_.begin() + i, cands_.begin() + j, CandidateLess);
            i = j;
        }
    }

    /// Stable LSD radix sort of a by bits [lo, hi) (digits of <= 11 bits, fixed blocks).
    static void RadixSort(std::vector<uint64_t> &a, int lo, int hi) {
        const int passes = (hi - lo + 10) / 11;
        if (passes == 0) return;
        const int kDigit = (hi - lo + passes - 1) / passes;
        const size_t kBuckets = size_t(1) << kDigit;
        const size_t n = a.size();
        const size_t nBlocks = std::clamp<size_t>(n >> 15, 1, 64);
        const size_t blockSize = (n + nBlocks - 1) / nBlocks;
        std::vector<uint64_t> tmp(n);
        std::vector<uint32_t> hist(nBlocks * kBuckets);
        for (int shift = lo; shift < hi; shift += kDigit) {
            std::fill(hist.begin(), hist.end(), 0u);
            tbb::parallel_for(size_t(0), nBlocks, [&](size_t b) {
                uint32_t *h = &hist[b * kBuckets];
                for (size_t i = b * blockSize; i < std::min(n, (b + 1) * blockSize); ++i)
                    ++h[(a[i] >> shift) & (kBuckets - 1)];
            });
            // Exclusive prefix in (digit, block) order; a digit shared by all: nothing to do.
            uint32_t total = 0;
            bool trivial = false;
            for (size_t d = 0; d < kBuckets; ++d) {
                uint32_t digitTotal = 0;
                for (size_t b = 0; b < nBlocks; ++b) {
                    uint32_t c = hist[b * kBuckets + d];
                    hist[b * kBuckets + d] = total;
                    total += c;
                    digitTotal += c;
                }
                if (digitTotal == n) trivial = true;
            }
            if (trivial) continue;
            tbb::parallel_for(size_t(0), nBlocks, [&](size_t b) {
                uint32_t *h = &hist[b * kBuckets];
                for (size_t i = b * blockSize; i < std::min(n, (b + 1) * blockSize); ++i)
                    tmp[h[(a[i] >> shift) & (kBuckets - 1)]++] = a[i];
            });
            a.swap(tmp);
        }
    }

    void BuildCells() {
        for (uint32_t i = 0; i < cands_.size(); ++i) {
            uint64_t key = cands_[i].key >> kPriorityBits;
            if (i == 0 || key != (cands_[i - 1].key >> kPriorityBits)) {
                Cell c;
                c.begin = c.next = i;
                Vec3f p = cands_[i].p;
                c.x = grid_.Coord(p.x, 0);
                c.y = grid_.Coord(p.y, 1);
                c.z = grid_.Coord(p.z, 2);
                cells_.push_back(c);
            }
            cells_.back().end = i + 1;
        }
    }

    /// Fills neighbours_: for every cell, the index of each existing cell of the 3x3x3 block
    /// around it (kNoCell where there is none), by offset code (dx + 1) + 3 (dy + 1) + 9 (dz + 1).
    /// Cells of size 2r: every point within r of a point of the cell is in the block. By merge
    /// joins: in the order of the linear index x + X (y + Y z), a fixed offset keeps the order,
    /// so each of the 26 offsets is one pass of two pointers over the sorted cells.
    void FindNeighbours() {
        const size_t nc = cells_.size();
        neighbours_.assign(nc, Neighbours{});
        const uint64_t X = grid_.dims[0], Y = grid_.dims[1];
        std::vector<std::pair<uint64_t, uint32_t>> lin(nc);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nc, 4096), [&](auto range) {
            for (size_t ci = range.begin(); ci < range.end(); ++ci) {
                const Cell &c = cells_[ci];
                lin[ci] = {c.x + X * (c.y + Y * uint64_t(c.z)), uint32_t(ci)};
            }
        });
        tbb::parallel_sort(lin.begin(), lin.end());
        tbb::parallel_for(0, 27, [&](int code) {
            const int dx = code % 3 - 1, dy = code / 3 % 3 - 1, dz = code / 9 - 1;
            if (code == 13) {
                for (size_t ci = 0; ci < nc; ++ci) neighbours_[ci].cell[13] = uint32_t(ci);
                return;
            }
            const int64_t off = dx + int64_t(X) * (dy + int64_t(Y) * dz);
            size_t j = 0;
            for (size_t i = 0; i < nc; ++i) {
                const Cell &c = cells_[lin[i].second];
                const int64_t x = int64_t(c.x) + dx, y = int64_t(c.y) + dy, z = int64_t(c.z) + dz;
                if (x < 0 || y < 0 || z < 0 || x >= int64_t(grid_.dims[0]) || y >= int64_t(grid_.dims[1]) ||
                    z >= int64_t(grid_.dims[2]))
                    continue;
                const uint64_t target = uint64_t(int64_t(lin[i].first) + off);
                while (j < nc && lin[j].first < target) ++j;
                if (j < nc && lin[j].first == target) neighbours_[lin[i].second].cell[code] = lin[j].second;
            }
        });
    }

    /// Squared distances from p (in cell c) to the boxes of the 27 cells around c, per axis:
    /// t[a][o] for offset o - 1 along axis a; the distance to neighbour `code` is
    /// t[0][code % 3] + t[1][code / 3 % 3] + t[2][code / 9].
    struct OffsetDistances {
        float t[3][3];
        float operator()(uint8_t code) const { return t[0][code % 3] + t[1][code / 3 % 3] + t[2][code / 9]; }
    };
    OffsetDistances CellOffsets(Vec3f p, const Cell &c) const {
        OffsetDistances d;
        const uint32_t coord[3] = {c.x, c.y, c.z};
        for (int a = 0; a < 3; ++a) {
            float u = std::max(0.f, p[a] - (grid_.origin[a] + float(coord[a]) * grid_.cellSize));
            float v = std::max(0.f, grid_.cellSize - u);
            d.t[a][0] = u * u;
            d.t[a][1] = 0;
            d.t[a][2] = v * v;
        }
        return d;
    }

    /// True if an accepted sample lies closer than r to p (p belongs to cell ci). Cells have
    /// size 2r: along each axis only the neighbour on the side of p's half of the cell can hold
    /// a point within r (both when p is within rounding of the middle), so at most 8 of the 27
    /// cells are visited, and the edge / corner ones only if their box is within r.
    bool Conflicts(Vec3f p, uint32_t ci) const {
        const float r2 = r_ * r_;
        const Neighbours &nb = neighbours_[ci];
        const Cell &own = cells_[ci];
        for (uint32_t i = own.begin; i < own.begin + own.accepted; ++i)
            if (DistanceSquared(p, pos_[i]) < r2) return true;
        const OffsetDistances box = CellOffsets(p, own);
        const float lim = r2 * kBoxMargin;
        int side[3][3], ns[3];
        for (int a = 0; a < 3; ++a) {
            ns[a] = 0;
            side[a][ns[a]++] = 1;
            if (box.t[a][0] < lim) side[a][ns[a]++] = 0;
            if (box.t[a][2] < lim) side[a][ns[a]++] = 2;
        }
        for (int iz = 0; iz < ns[2]; ++iz)
            for (int iy = 0; iy < ns[1]; ++iy)
                for (int ix = 0; ix < ns[0]; ++ix) {
                    const int ox = side[0][ix], oy = side[1][iy], oz = side[2][iz];
                    const int code = ox + 3 * oy + 9 * oz;
                    if (code == 13) continue;
                    const uint32_t n = nb.cell[code];
                    if (n == kNoCell) continue;
                    const Occupancy c = occupancy_[n];
                    if (c.accepted == 0 || box.t[0][ox] + box.t[1][oy] + box.t[2][oz] >= lim) continue;
                    for (uint32_t i = c.begin; i < c.begin + c.accepted; ++i)
                        if (DistanceSquared(p, pos_[i]) < r2) return true;
                }
        return false;
    }

    /// One dart-throwing step of cell ci: tries its untried candidates in priority order and accepts
    /// the first one at distance >= r from every accepted sample; at most one per call.
    void TryAccept(uint32_t ci) {
        Cell &c = cells_[ci];
        while (c.next < c.end) {
            bool ok = !Conflicts(pos_[c.next], ci);
            if (ok) {
                std::swap(cands_[c.begin + c.accepted], cands_[c.next]);
                std::swap(pos_[c.begin + c.accepted], pos_[c.next]);
                ++c.accepted;
                occupancy_[ci].accepted = c.accepted;
                ++c.next;
                return;
            }
            ++c.next;
        }
    }

    static constexpr size_t kSerialGroup = 2048;
    void ThrowDarts() {
        // The conflict tests read positions and occupancy only: compact copies (12 and 8 bytes
        // instead of 24 and 28) halve the memory they sweep in every round.
        pos_.resize(cands_.size());
        tbb::parallel_for(tbb::blocked_range<size_t>(0, cands_.size(), 1 << 14), [&](auto range) {
            for (size_t i = range.begin(); i < range.end(); ++i) pos_[i] = cands_[i].p;
        });
        occupancy_.resize(cells_.size());
        for (size_t ci = 0; ci < cells_.size(); ++ci) occupancy_[ci] = {cells_[ci].begin, 0};
        std::vector<uint32_t> active[8];
        for (uint32_t i = 0; i < cells_.size(); ++i) active[cells_[i].PhaseGroup()].push_back(i);
        bool any = true;
        while (any) {
            any = false;
            for (auto &group : active) {
                // Cells of one parity group are >= 2 cells (>= 4r) apart: no two of them read or
                // write a common cell, so the order inside the group does not matter.
                // Small groups (the later rounds) run on the calling thread: a parallel loop's
                // synchronisation costs more than their work, most of all on a loaded machine.
                if (group.size() < kSerialGroup) {
                    for (uint32_t ci : group) TryAccept(ci);
                } else {
                    tbb::parallel_for(tbb::blocked_range<size_t>(0, group.size(), 512), [&](auto range) {
                        for (size_t i = range.begin(); i < range.end(); ++i) TryAccept(group[i]);
                    });
                }
                std::erase_if(group, [&](uint32_t ci) { return cells_[ci].next >= cells_[ci].end; });
                any |= !group.empty();
            }
        }
    }

    std::vector<SurfaceSample> Emit() {
        // Sample numbering: cells in Morton order, accepted prefix in acceptance order.
        std::vector<uint32_t> base(cells_.size() + 1, 0);
        for (size_t i = 0; i < cells_.size(); ++i) base[i + 1] = base[i] + cells_[i].accepted;
        const uint32_t n = base.back();
        // Monte Carlo Voronoi areas: every candidate goes to its nearest sample (ties: lower
        // sample index).
        const bool monteCarlo = opt_.areas == SampleAreas::MonteCarlo;
        std::vector<uint32_t> owner(monteCarlo ? cands_.size() : 0, ~0u);
        if (monteCarlo) tbb::parallel_for(tbb::blocked_range<size_t>(0, cells_.size(), 256), [&](auto range) {
            for (size_t ci = range.begin(); ci < range.end(); ++ci) {
                const Neighbours &nb = neighbours_[ci];
                for (uint32_t i = cells_[ci].begin; i < cells_[ci].end; ++i) {
                    const Vec3f p = cands_[i].p;
                    const OffsetDistances box = CellOffsets(p, cells_[ci]);
                    float best = std::numeric_limits<float>::infinity();
                    uint32_t who = ~0u;
                    for (int k = 0; k < 27; ++k) {  // own cell first: prunes the rest
                        const uint8_t code = uint8_t(k == 0 ? 13 : k == 13 ? 0 : k);
                        const uint32_t nc = nb.cell[code];
                        if (nc == kNoCell) continue;
                        const Cell &c = cells_[nc];
                        if (c.accepted == 0 || box(code) > best * kBoxMargin) continue;
                        for (uint32_t q = 0; q < c.accepted; ++q) {
                            float d2 = DistanceSquared(p, cands_[c.begin + q].p);
                            uint32_t sample = base[nc] + q;
                            if (d2 < best || (d2 == best && sample < who)) { best = d2; who = sample; }
                        }
                    }
                    owner[i] = who;
                }
            }
        });
        std::vector<double> area(n, 0.0);
        double assigned = 0;
        for (size_t i = 0; i < owner.size(); ++i)
            if (owner[i] != ~0u) { area[owner[i]] += candidateArea_; assigned += candidateArea_; }
        // Every candidate lies within r of a sample (maximality), so nothing is lost; renormalise
        // anyway so that sum A_j is the mesh area by construction.
        double scale = assigned > 0 ? candidateArea_ * double(cands_.size()) / assigned : 1.0;
        if (opt_.areas == SampleAreas::Voronoi && n > 0) {
            std::vector<Vec3f> pos(n);
            std::vector<uint32_t> tri(n);
            for (size_t ci = 0; ci < cells_.size(); ++ci)
                for (uint32_t q = 0; q < cells_[ci].accepted; ++q) {
                    pos[base[ci] + q] = cands_[cells_[ci].begin + q].p;
                    tri[base[ci] + q] = cands_[cells_[ci].begin + q].tri;
                }
            area = detail::RestrictedVoronoiAreas(mesh_, pos, r_, tri);
            double sum = 0;
            for (double a : area) sum += a;
            // The diagram partitions the surface: sum = mesh area up to rounding; normalise it
            // away so that sum A_j is the mesh area by construction.
            scale = sum > 0 ? candidateArea_ * double(cands_.size()) / sum : 1.0;
        }
        if (opt_.areas == SampleAreas::Uniform && n > 0) {
            std::fill(area.begin(), area.end(), candidateArea_ * double(cands_.size()) / n);
            scale = 1;
        }

        std::vector<SurfaceSample> out(n);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, cells_.size(), 256), [&](auto range) {
            for (size_t ci = range.begin(); ci < range.end(); ++ci)
                for (uint32_t q = 0; q < cells_[ci].accepted; ++q) {
                    const Candidate &c = cands_[cells_[ci].begin + q];
                    SurfaceSample &s = out[base[ci] + q];
                    s.p = c.p;
                    s.n = SampleNormal(mesh_, c.tri, c.p);
                    s.area = float(area[base[ci] + q] * scale);
                    s.object = object_;
                }
        });
        return out;
    }

    const TriangleMeshView &mesh_;
    float r_;
    uint32_t object_;
    SurfaceSamplerOptions opt_;
    Grid grid_;
    double candidateArea_ = 0;
    std::vector<Candidate> cands_;
    std::vector<Cell> cells_;
    std::vector<Vec3f> pos_;  ///< cands_[i].p, during ThrowDarts
    struct Occupancy {
        uint32_t begin, accepted;  ///< mirrors Cell::begin, Cell::accepted
    };
    std::vector<Occupancy> occupancy_;
    static constexpr uint32_t kNoCell = ~0u;
    struct Neighbours {
        /// cell[(dx + 1) + 3 (dy + 1) + 9 (dz + 1)]: the neighbour at that offset, or kNoCell.
        uint32_t cell[27];
        Neighbours() { std::fill(std::begin(cell), std::end(cell), kNoCell); }
    };
    std::vector<Neighbours> neighbours_;
};

double ExpectedSampleCount(double area, float radius) {
    return radius > 0 ? area / (kAreaPerSampleFactor * double(radius) * radius) : 0.0;
}

// ---- CGAL point set (inspection) ----------------------------------------------------------------

using Kernel = CGAL::Simple_cartesian<double>;
using Point3 = Kernel::Point_3;
using Vector3 = Kernel::Vector_3;
using PointSet = CGAL::Point_set_3<Point3, Vector3>;

struct SamplePointSet {
    PointSet ps;
    PointSet::Property_map<float> area;
    PointSet::Property_map<uint32_t> object;
};

/// Copies samples into a CGAL Point_set_3 with normal, "area" and "object" property maps.
void FillPointSet(std::span<const SurfaceSample> samples, SamplePointSet *out) {
    PointSet &ps = out->ps;
    ps.add_normal_map();
    out->area = ps.add_property_map<float>("area", 0.f).first;
    out->object = ps.add_property_map<uint32_t>("object", 0u).first;
    ps.reserve(samples.size());
    for (const SurfaceSample &s : samples) {
        auto it = ps.insert(Point3(s.p.x, s.p.y, s.p.z), Vector3(s.n.x, s.n.y, s.n.z));
        out->area[*it] = s.area;
        out->object[*it] = s.object;
    }
}

}  // namespace

bool SurfaceSamplerOptions::IsValid(std::string *why) const {
    if (!(candidatesPerDisk >= 1 && candidatesPerDisk <= 1000)) {
        if (why) *why = "SurfaceSamplerOptions::candidatesPerDisk must be in [1, 1000]";
        return false;
    }
    return true;
}

double MeshArea(const TriangleMeshView &mesh) {
    double a = 0;
    for (size_t t = 0; t < mesh.indices.size() / 3; ++t) a += TriangleArea(Triangle(mesh, t));
    return a;
}

Bounds3f MeshBounds(const TriangleMeshView &mesh) {
    Bounds3f b;
    for (uint32_t i : mesh.indices) b.Extend(mesh.positions[i]);
    return b;
}

std::vector<SurfaceSample> SampleMeshPoissonDisk(const TriangleMeshView &mesh, float radius,
                                                 uint32_t object,
                                                 const SurfaceSamplerOptions &options) {
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    if (!(radius > 0) || !std::isfinite(radius))
        throw std::invalid_argument("SampleMeshPoissonDisk: radius must be positive and finite");
    CheckMesh(mesh);
    return PoissonDiskSampler(mesh, radius, object, options).Run();
}

float ResolveSampleRadius(double objectArea, float minMeanFreePath, const CommonOptions &options) {
    if (!(objectArea > 0)) return 0;
    if (options.surfaceSamplesPerObject > 0)
        return float(std::sqrt(objectArea / (kAreaPerSampleFactor * double(options.surfaceSamplesPerObject))));
    if (options.sampleRadius > 0) return options.sampleRadius;
    return options.radiusPerMfp * minMeanFreePath;
}

SurfaceSampleSet GenerateSurfaceSamples(const SceneInput &scene, const CommonOptions &options,
                                        Stats *stats) {
    Timer timer;
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(why);
    SurfaceSampleSet set;
    set.objects.resize(scene.objects.size());
    double expected = 0;
    int64_t culled = 0;
    // Spatially varying media (CameraSample::medium): the spacing follows the smallest mean
    // free path over the object's medium and the media of its camera samples.
    std::vector<float> cameraMinMfp(scene.objects.size(), std::numeric_limits<float>::infinity());
    for (const CameraSample &c : scene.cameraSamples) {
        if (c.medium == kObjectMedium || c.object >= scene.objects.size() ||
            c.medium >= scene.media.size())
            continue;
        RGB m = scene.media[c.medium].MeanFreePath();
        cameraMinMfp[c.object] = std::min(cameraMinMfp[c.object], std::min(m.r, std::min(m.g, m.b)));
    }
    for (size_t k = 0; k < scene.objects.size(); ++k) {
        const TranslucentObject &obj = scene.objects[k];
        if (obj.medium >= scene.media.size())
            throw std::invalid_argument("GenerateSurfaceSamples: object " + std::to_string(k) +
                                        " refers to medium " + std::to_string(obj.medium) +
                                        " but only " + std::to_string(scene.media.size()) + " exist");
        CheckMesh(obj.mesh);
        ObjectSampleRange &range = set.objects[k];
        range.surfaceArea = MeshArea(obj.mesh);
        range.culled = scene.frustum && scene.frustum->Culls(MeshBounds(obj.mesh));
        if (range.culled) { ++culled; continue; }
        RGB mfp = scene.media[obj.medium].MeanFreePath();
        float minMfp = std::min({mfp.r, mfp.g, mfp.b, cameraMinMfp[k]});
        range.radius = ResolveSampleRadius(range.surfaceArea, minMfp, options);
        if (range.surfaceArea > 0 && !(range.radius > 0 && std::isfinite(range.radius)))
            throw std::invalid_argument("GenerateSurfaceSamples: object " + std::to_string(k) +
                                        " gets an invalid sample radius " + std::to_string(range.radius));
        expected += ExpectedSampleCount(range.surfaceArea, range.radius);
    }
    if (expected > double(options.maxSurfaceSamples)) {
        std::ostringstream msg;
        msg << "GenerateSurfaceSamples: about " << int64_t(expected) << " surface samples would be needed ("
            << "~" << int64_t(expected * (sizeof(SurfaceSample) + 64) / (1 << 20))
            << " MiB for samples and hierarchy, plus ~"
            << int64_t(expected * (15 * kAreaPerSampleFactor / M_PI) * (2 * sizeof(Candidate) + 8) / (1 << 20))
            << " MiB transient), more than CommonOptions::maxSurfaceSamples = " << options.maxSurfaceSamples
            << "; check the units of the medium coefficients or raise sampleRadius";
        throw std::invalid_argument(msg.str());
    }
    SurfaceSamplerOptions so;
    so.seed = options.seed;
    so.areas = options.sampleAreas;
    tbb::task_arena arena(options.nthreads > 0 ? options.nthreads : tbb::task_arena::automatic);
    arena.execute([&] {
        for (size_t k = 0; k < scene.objects.size(); ++k) {
            ObjectSampleRange &range = set.objects[k];
            range.first = uint32_t(set.samples.size());
            if (range.culled || !(range.radius > 0)) continue;
            std::vector<SurfaceSample> s = SampleMeshPoissonDisk(scene.objects[k].mesh, range.radius, uint32_t(k), so);
            if (set.samples.size() + s.size() > std::numeric_limits<uint32_t>::max())
                throw std::invalid_argument("GenerateSurfaceSamples: more than 2^32 samples");
            range.count = uint32_t(s.size());
            set.samples.insert(set.samples.end(), s.begin(), s.end());
        }
    });
    if (stats) {
        stats->counts.surfaceSamples = int64_t(set.samples.size());
        stats->counts.culledObjects = culled;
        stats->seconds.surfaceSamples = timer.Seconds();
    }
    return set;
}

bool WriteSurfaceSamplesPly(const SurfaceSampleSet &set, const std::string &path) {
    SamplePointSet sps;
    FillPointSet(set.samples, &sps);
    std::ofstream os(path, std::ios::binary);
    if (!os) return false;
    CGAL::IO::set_binary_mode(os);
    return CGAL::IO::write_PLY(os, sps.ps) && bool(os);
}

}  // namespace dms
