// Column clustering of a reduced light matrix (Hasan et al. 2007 and the
// LightSlice refinement, Ou & Pellacini 2011): sampling clustering, cluster cost, top-down
// splitting and representative selection.
#include "lights/light_clustering_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <utility>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

namespace dms::lightclustering {

namespace {

/// Dot product with a fixed 8-lane accumulation order (vectorisable, thread-independent).
float Dot(const float *a, const float *b, size_t n) {
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        for (int l = 0; l < 8; ++l) acc[l] += a[i + l] * b[i + l];
    float tail = 0;
    for (; i < n; ++i) tail += a[i] * b[i];
    return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail;
}

double ScalarNorm(const ColumnMatrix &m, size_t i) {
    const float *c = m.Column(i);
    double s = 0;
    for (size_t k = 0; k < m.dim; ++k) s += double(c[k]) * c[k];
    return std::sqrt(s);
}

std::vector<Cluster> Singletons(std::span<const uint32_t> columns) {
    std::vector<Cluster> out;
    out.reserve(columns.size());
    for (uint32_t i : columns) out.push_back(Cluster{i});
    return out;
}

/// alpha_i = ||rho_i|| S - rho_i . s for the given columns (S = sum of norms, s = sum of columns).
std::vector<double> SamplingWeights(const ColumnMatrix &m, std::span<const uint32_t> columns,
                                    std::span<const double> norms) {
    double S = 0;
    std::vector<double> s(m.dim, 0.0);
    for (size_t k = 0; k < columns.size(); ++k) {
        S += norms[k];
        const float *c = m.Column(columns[k]);
        for (size_t d = 0; d < m.dim; ++d) s[d] += c[d];
    }
    std::vector<double> alpha(columns.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, columns.size()), [&](const auto &r) {
        for (size_t k = r.begin(); k != r.end(); ++k) {
            const float *c = m.Column(columns[k]);
            double dot = 0;
            for (size_t d = 0; d < m.dim; ++d) dot += c[d] * s[d];
            alpha[k] = std::max(0.0, norms[k] * S - dot);
        }
    });
    double sumAlpha = 0;
    for (double a : alpha) sumAlpha += a;
    // All columns (nearly) parallel: d() carries no information; fall back to the norms.
    if (!(sumAlpha > 1e-9 * S * S))
        for (size_t k = 0; k < columns.size(); ++k) alpha[k] = norms[k];
    return alpha;
}

}  // namespace

std::vector<float> ChannelNorms(const ColumnMatrix &m) {
    std::vector<float> out(m.numColumns * m.channels);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m.numColumns), [&](const auto &r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const float *c = m.Column(i);
            for (int ch = 0; ch < m.channels; ++ch) {
                double s = 0;
                for (size_t k = ch; k < m.dim; k += m.channels) s += double(c[k]) * c[k];
                out[i * m.channels + ch] = float(std::sqrt(s));
            }
        }
    });
    return out;
}

std::vector<Cluster> SamplingClustering(const ColumnMatrix &m, int numClusters, uint64_t seed,
                                        Cluster *zeroColumns) {
    zeroColumns->clear();
    std::vector<uint32_t> columns;
    std::vector<double> norms;
    for (size_t i = 0; i < m.numColumns; ++i) {
        double nrm = ScalarNorm(m, i);
        if (nrm > 0) {
            columns.push_back(uint32_t(i));
            norms.push_back(nrm);
        } else {
            zeroColumns->push_back(uint32_t(i));
        }
    }
    if (columns.empty()) return {};
    if (size_t(numClusters) >= columns.size()) return Singletons(columns);

    // Draw centres i.i.d. proportionally to alpha; duplicates accumulate weight 1/(c p).
    std::vector<double> alpha = SamplingWeights(m, columns, norms);
    std::vector<double> cdf(alpha.size());
    double run = 0;
    for (size_t k = 0; k < alpha.size(); ++k) cdf[k] = (run += alpha[k]);
    Rng rng(seed, 0x5eed, 1);
    std::map<size_t, double> centreWeights;  // ordered: deterministic centre order
    for (int draw = 0; draw < numClusters; ++draw) {
        double u = rng.Uniform() * run;
        size_t k = size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        k = std::min(k, cdf.size() - 1);
        while (!(alpha[k] > 0)) k = (k + 1) % alpha.size();  // never a zero-weight column
        centreWeights[k] += run / (double(numClusters) * alpha[k]);
    }
    std::vector<size_t> centres;
    std::vector<double> weights;
    for (auto [k, w] : centreWeights) {
        centres.push_back(k);
        weights.push_back(w);
    }

    // Assign every column to the centre minimising w_k (|rho_k||rho_i| - rho_k . rho_i).
    std::vector<uint32_t> owner(columns.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, columns.size()), [&](const auto &r) {
        for (size_t k = r.begin(); k != r.end(); ++k) {
            const float *ci = m.Column(columns[k]);
            double best = std::numeric_limits<double>::infinity();
            uint32_t bestC = 0;
            for (size_t c = 0; c < centres.size(); ++c) {
                size_t kc = centres[c];
                double d = kc == k ? 0.0
                                   : norms[kc] * norms[k] - Dot(m.Column(columns[kc]), ci, m.dim);
                d = weights[c] * std::max(0.0, d);
                if (d < best) {
                    best = d;
                    bestC = uint32_t(c);
                }
            }
            owner[k] = bestC;
        }
    });
    std::vector<Cluster> clusters(centres.size());
    for (size_t k = 0; k < columns.size(); ++k) clusters[owner[k]].push_back(columns[k]);
    std::erase_if(clusters, [](const Cluster &c) { return c.empty(); });
    return clusters;
}

/// Per-column, per-channel norms over all rows of a row-major matrix.
std::vector<RGB> RowMajorColumnNorms(const std::vector<RGB> &matrix, size_t numRows, size_t m) {
    std::vector<RGB> norms(m);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 64), [&](const auto &r) {
        std::vector<double> acc(3 * r.size(), 0.0);
        for (size_t j = 0; j < numRows; ++j)
            for (size_t i = r.begin(); i != r.end(); ++i)
                for (int c = 0; c < 3; ++c) {
                    double v = matrix[j * m + i][c];
                    acc[3 * (i - r.begin()) + c] += v * v;
                }
        for (size_t i = r.begin(); i != r.end(); ++i)
            for (int c = 0; c < 3; ++c)
                norms[i][c] = float(std::sqrt(acc[3 * (i - r.begin()) + c]));
    });
    return norms;
}

/// Column-major copy of the given rows: channels 3 (RGB entries) or 1 (RGB length, as the
/// authors' global clustering).
ColumnMatrix ToColumns(const std::vector<RGB> &matrix, size_t m, std::span<const uint32_t> rowIds,
                     int channels) {
    ColumnMatrix cm;
    cm.numColumns = m;
    cm.channels = channels;
    cm.dim = rowIds.size() * channels;
    cm.data.resize(cm.numColumns * cm.dim);
    for (size_t jl = 0; jl < rowIds.size(); ++jl) {
        const RGB *row = matrix.data() + size_t(rowIds[jl]) * m;
        for (size_t i = 0; i < m; ++i) {
            float *dst = cm.data.data() + i * cm.dim + jl * channels;
            if (channels == 3) {
                dst[0] = row[i].r;
                dst[1] = row[i].g;
                dst[2] = row[i].b;
            } else {
                dst[0] = std::sqrt(row[i].r * row[i].r + row[i].g * row[i].g + row[i].b * row[i].b);
            }
        }
    }
    return cm;
}

double ClusterCost(const ColumnMatrix &m, std::span<const float> channelNorms,
                   std::span<const uint32_t> members) {
    if (members.size() < 2) return 0;
    std::vector<double> sum(m.dim, 0.0);
    std::vector<double> sumNorm(m.channels, 0.0);
    for (uint32_t i : members) {
        const float *c = m.Column(i);
        for (size_t k = 0; k < m.dim; ++k) sum[k] += c[k];
        for (int ch = 0; ch < m.channels; ++ch) sumNorm[ch] += channelNorms[i * m.channels + ch];
    }
    double cost = 0;
    for (int ch = 0; ch < m.channels; ++ch) {
        double len2 = 0;
        for (size_t k = ch; k < m.dim; k += m.channels) len2 += sum[k] * sum[k];
        cost += sumNorm[ch] * sumNorm[ch] - len2;
    }
    return std::max(0.0, cost);
}

namespace {

/// Splits `members` (>= 2) in two by projection (see RefineClusters).
std::pair<Cluster, Cluster> SplitCluster(const ColumnMatrix &m, std::span<const float> scalarNorms,
                                         const Cluster &members) {
    // The two columns of largest norm (ties: lower index) span the projection line.
    size_t a = 0, b = 1;
    if (scalarNorms[members[b]] > scalarNorms[members[a]]) std::swap(a, b);
    for (size_t k = 2; k < members.size(); ++k) {
        float nk = scalarNorms[members[k]];
        if (nk > scalarNorms[members[a]]) {
            b = a;
            a = k;
        } else if (nk > scalarNorms[members[b]]) {
            b = k;
        }
    }
    const float *ca = m.Column(members[a]), *cb = m.Column(members[b]);
    std::vector<float> dir(m.dim);
    for (size_t k = 0; k < m.dim; ++k) dir[k] = cb[k] - ca[k];
    std::vector<double> t(members.size());
    double tMin = std::numeric_limits<double>::infinity(), tMax = -tMin;
    for (size_t k = 0; k < members.size(); ++k) {
        t[k] = Dot(m.Column(members[k]), dir.data(), m.dim);
        tMin = std::min(tMin, t[k]);
        tMax = std::max(tMax, t[k]);
    }
    double mid = 0.5 * (tMin + tMax);
    std::pair<Cluster, Cluster> halves;
    for (size_t k = 0; k < members.size(); ++k)
        (t[k] < mid ? halves.first : halves.second).push_back(members[k]);
    if (halves.first.empty() || halves.second.empty()) {
        // Degenerate range: median split in projection order (ties by column index).
        std::vector<size_t> order(members.size());
        for (size_t k = 0; k < order.size(); ++k) order[k] = k;
        std::sort(order.begin(), order.end(), [&](size_t x, size_t y) {
            return t[x] != t[y] ? t[x] < t[y] : members[x] < members[y];
        });
        halves.first.clear();
        halves.second.clear();
        for (size_t k = 0; k < order.size(); ++k)
            (k < order.size() / 2 ? halves.first : halves.second).push_back(members[order[k]]);
    }
    return halves;
}

}  // namespace

std::vector<Cluster> RefineClusters(const ColumnMatrix &m, std::vector<Cluster> clusters,
                                    size_t budget, size_t fixedClusters) {
    std::vector<float> chNorms = ChannelNorms(m);
    std::vector<float> scalarNorms(m.numColumns);
    for (size_t i = 0; i < m.numColumns; ++i) {
        double s = 0;
        for (int ch = 0; ch < m.channels; ++ch)
            s += double(chNorms[i * m.channels + ch]) * chNorms[i * m.channels + ch];
        scalarNorms[i] = float(std::sqrt(s));
    }
    // Max-heap on cost; ties broken by the lower slot index (deterministic).
    using Entry = std::pair<double, int64_t>;
    auto less = [](const Entry &x, const Entry &y) {
        return x.first != y.first ? x.first < y.first : x.second > y.second;
    };
    std::priority_queue<Entry, std::vector<Entry>, decltype(less)> heap(less);
    std::vector<Cluster> done, slots;
    auto add = [&](Cluster &&c) {
        double cost = ClusterCost(m, chNorms, c);
        if (cost > 0) {
            heap.push({cost, int64_t(slots.size())});
            slots.push_back(std::move(c));
        } else {
            done.push_back(std::move(c));
        }
    };
    for (Cluster &c : clusters) add(std::move(c));
    while (!heap.empty() && heap.size() + done.size() + fixedClusters < budget) {
        Cluster top = std::move(slots[heap.top().second]);
        heap.pop();
        auto [left, right] = SplitCluster(m, scalarNorms, top);
        add(std::move(left));
        add(std::move(right));
    }
    while (!heap.empty()) {
        done.push_back(std::move(slots[heap.top().second]));
        heap.pop();
    }
    return done;
}

std::vector<Cluster> SplitZeroColumns(const Cluster &zero, size_t chunks) {
    std::vector<Cluster> out;
    if (zero.empty()) return out;
    chunks = std::clamp<size_t>(chunks, 1, zero.size());
    for (size_t c = 0; c < chunks; ++c)
        out.emplace_back(zero.begin() + c * zero.size() / chunks,
                         zero.begin() + (c + 1) * zero.size() / chunks);
    return out;
}

WeightedLight PickRepresentative(std::span<const uint32_t> members,
                                 std::span<const RGB> globalNorms, bool perChannelWeights,
                                 Rng &rng) {
    auto scalar = [&](uint32_t i) {
        RGB g = globalNorms[i];
        return std::sqrt(double(g.r) * g.r + double(g.g) * g.g + double(g.b) * g.b);
    };
    double total = 0;
    double sumCh[3] = {0, 0, 0};
    for (uint32_t i : members) {
        total += scalar(i);
        for (int c = 0; c < 3; ++c) sumCh[c] += globalNorms[i][c];
    }
    if (!(total > 0))  // zero cluster: uniform choice, weight = cluster size (unbiased)
        return {members[rng.UniformInt(uint32_t(members.size()))], RGB(float(members.size()))};
    double u = rng.Uniform() * total, run = 0;
    size_t pick = members.size() - 1;
    for (size_t k = 0; k < members.size(); ++k) {
        run += scalar(members[k]);
        if (u < run && scalar(members[k]) > 0) {
            pick = k;
            break;
        }
    }
    while (!(scalar(members[pick]) > 0)) --pick;  // guard against rounding at the end
    uint32_t rep = members[pick];
    double w = total / scalar(rep);
    WeightedLight out{rep, RGB(float(w))};
    if (perChannelWeights)
        for (int c = 0; c < 3; ++c)
            if (globalNorms[rep][c] > 0) out.weight[c] = float(sumCh[c] / globalNorms[rep][c]);
    return out;
}

}  // namespace dms::lightclustering
