// dms_pbrt/scene_description.h: a parsed pbrt-v4 scene, before any object is created.
//
// As in pbrt-v4, the parser records entities (a type name, its parameters, its transform and the
// file location it came from); the host's Create() functions turn them into cameras, lights,
// materials and the integrator, reading their parameters through ParameterDictionary and
// reporting unknown/unused ones with their location. Shapes arrive already as triangle meshes
// (in object space), because every shape our scenes use is tessellated.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <dms/geometry.h>
#include <dms_pbrt/file_loc.h>
#include <dms_pbrt/paramdict.h>
#include <dms_pbrt/transform.h>

namespace dms::pbrt {

/// A triangle mesh in object space. Triangles are counter-clockwise seen from the side the
/// geometric normal Cross(p1 - p0, p2 - p0) points to. `n` and `uv` are empty or per vertex.
struct TriangleMesh {
    std::vector<Vec3f> p;
    std::vector<Vec3f> n;
    std::vector<std::array<float, 2>> uv;
    std::vector<uint32_t> indices;
    size_t TriangleCount() const { return indices.size() / 3; }
};

struct SceneEntity {
    std::string name;  ///< the type, e.g. "perspective", "diffuse", "infinite"
    FileLoc loc;
    ParameterDictionary parameters;
};

struct TransformedSceneEntity : SceneEntity {
    Transform renderFromObject;  ///< render space == world space in this host
};

/// Texture "texName" "float"|"spectrum" "class" params: `name` is the class ("imagemap",
/// "checkerboard", ...), created by the host (textures.h) with the CTM at the directive.
struct TextureSceneEntity : TransformedSceneEntity {
    std::string texName;    ///< the name materials refer to ("texture reflectance" "texName")
    std::string valueType;  ///< "float" or "spectrum" (separate namespaces, as in pbrt-v4)
};

struct CameraSceneEntity : SceneEntity {
    Transform cameraFromWorld;  ///< the CTM at the Camera directive
};

struct ShapeSceneEntity {
    std::string name;  ///< "trianglemesh", "plymesh", "sphere", "bilinearmesh"
    FileLoc loc;
    std::shared_ptr<const TriangleMesh> mesh;  ///< object space, already tessellated/loaded
    Transform renderFromObject;
    bool reverseOrientation = false;  ///< the ReverseOrientation state at the Shape directive
    int materialIndex = -1;           ///< into SceneDescription::materials, or -1 ...
    std::string namedMaterial;        ///< ... or a NamedMaterial name (if non-empty)
    int areaLightIndex = -1;          ///< into SceneDescription::areaLights, or -1
};

/// ObjectBegin/ObjectEnd: shapes in the instance's own space.
struct InstanceDefinition {
    std::string name;
    FileLoc loc;
    std::vector<ShapeSceneEntity> shapes;
};

/// ObjectInstance: a use of a definition.
struct InstanceUse {
    std::string name;
    FileLoc loc;
    Transform renderFromInstance;
};

struct SceneDescription {
    CameraSceneEntity camera;  ///< pbrt-v4 default: "perspective" at the origin if absent
    SceneEntity film;          ///< default "rgb"
    SceneEntity sampler;       ///< default "zsobol" (only pixelsamples is read)
    SceneEntity integrator;    ///< default "dms"
    std::vector<SceneEntity> materials;                  ///< Material directives, in order
    std::map<std::string, SceneEntity> namedMaterials;   ///< MakeNamedMaterial (type in "type")
    std::vector<TransformedSceneEntity> lights;          ///< LightSource
    std::vector<TransformedSceneEntity> areaLights;      ///< AreaLightSource (used by shapes)
    std::vector<ShapeSceneEntity> shapes;
    std::map<std::string, InstanceDefinition> instanceDefinitions;
    std::vector<InstanceUse> instanceUses;
    std::string baseDirectory;  ///< directory of the main scene file (for relative paths)
    // ---- added by the parser (additive) ----
    SceneEntity filter;                 ///< PixelFilter (default "gaussian"); the host may ignore it
    std::vector<std::string> warnings;  ///< "file:line:col: warning: ..." lines, in order
    std::vector<std::string> files;     ///< every scene file read (main first, then Includes)
    size_t degenerateTrianglesSkipped = 0;  ///< over all shapes (each PLY counted once)
    std::vector<TextureSceneEntity> textures;  ///< Texture directives, in order
};

}  // namespace dms::pbrt
