// dms/sampling/camera_clusters.h: clusters of camera samples by position and normal, the rows of the
// sparse Surface-to-Camera matrix of the paper (Sec. 4.1, "Maximal BSSRDF vector"; Fig. 4).
//
// The paper clusters camera samples "with the same method used in LightSlice" (Ou & Pellacini
// 2011): every sample is a 6D point (p, n * s), with s a length that makes normals comparable to
// positions; the set is split recursively at the centre of its 6D bounding box along the box's
// largest dimension until a node holds at most ceil(N / count) samples. Diffusion never crosses
// objects, so a node holding samples of several objects is first split by object. Because the
// split is at the box centre (not the median), the number of clusters is only approximately
// `count` (usually somewhat more). Deterministic (no randomness), sequential.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <dms/export.h>
#include <dms/geometry.h>
#include <dms/scene_input.h>

namespace dms {

/// Options of BuildCameraClusters.
struct DMS_EXPORT CameraClusterOptions {
    /// Target number of clusters over all camera samples (paper: 4,096). > 0.
    int count = 4096;
    /// Length s that multiplies unit normals in the 6D split, scene units. 0: LightSlice's
    /// choice, (average side of the bounding box of all camera-sample positions) / 8. >= 0.
    float normalScale = 0;
    bool IsValid(std::string *why) const;
};

/// One cluster: the camera samples order[begin, end) of CameraClusters, all on one object.
struct CameraCluster {
    Bounds3f bounds;      ///< bounding box of the member positions
    Vec3f centre;         ///< centre of `bounds` (the kd-tree key of the paper's Fig. 4)
    Vec3f meanNormal;     ///< normalised mean of the member normals ((0,0,0) if they cancel)
    uint32_t object = 0;  ///< the members' TranslucentObject index
    uint32_t begin = 0, end = 0;
    uint32_t size() const { return end - begin; }
};

struct CameraClusters {
    std::vector<CameraCluster> clusters;  ///< sorted by object, then in kd-split order
    std::vector<uint32_t> order;  ///< camera-sample indices; each cluster owns a contiguous range
    float normalScale = 0;        ///< the s actually used
};

/// Clusters `samples` (positions, normals, objects of SceneInput::cameraSamples). An empty span
/// gives no clusters. Throws std::invalid_argument if !options.IsValid() or a sample has a
/// non-finite position or normal.
DMS_EXPORT CameraClusters BuildCameraClusters(std::span<const CameraSample> samples,
                                              const CameraClusterOptions &options = {});

}  // namespace dms
