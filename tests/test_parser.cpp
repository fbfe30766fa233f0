// Scene-format parser: tokens, parameter lists, every directive, graphics state, Include, errors
// (tests/bad_input/*.pbrt with "# expect:" / "# at:" comment lines), and the scenes in data/.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <dms_pbrt/paramdict.h>
#include <dms_pbrt/parser.h>
#include <dms_pbrt/tokenizer.h>

#include "shared_data.h"

using namespace dms;
using namespace dms::pbrt;
namespace fs = std::filesystem;

namespace {

const std::string kTestDir = DMS_TEST_DATA_DIR;

SceneDescription Parse(const std::string &text, ParseOptions opts = {}) {
    return ParseSceneString(text, "test.pbrt", opts);
}

// Parses and returns the error message (fails the test if there is none).
std::string ParseError(const std::string &text, ParseOptions opts = {}) {
    try {
        Parse(text, opts);
    } catch (const SceneError &e) {
        return e.what();
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return "";
}

void ExpectMatrix(const Transform &t, const double (&m)[4][4], double eps = 1e-6) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            EXPECT_NEAR(t.Matrix()[i][j], m[i][j], eps) << "element " << i << "," << j;
}

void ExpectVec(Vec3f a, Vec3f b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

}  // namespace

// ---------------------------------------------------------------- tokenizer
TEST(Tokenizer, TokensPositionsCommentsAndStrings) {
    Tokenizer tok("Shape # comment \"not a string\n  \"a \\\"b\\\" \\\\ \\n\"[1 -2.5e3]\n.5", "f");
    std::vector<Token> ts;
    while (auto t = tok.Next()) ts.push_back(*t);
    ASSERT_EQ(ts.size(), 7u);
    EXPECT_EQ(ts[0].text, "Shape");
    EXPECT_EQ(ts[0].line, 1);
    EXPECT_EQ(ts[0].column, 1);
    EXPECT_TRUE(ts[1].IsString());
    EXPECT_EQ(ts[1].line, 2);
    EXPECT_EQ(ts[1].column, 3);
    EXPECT_EQ(DequoteString(ts[1], "f"), "a \"b\" \\ \n");
    EXPECT_TRUE(ts[2].IsOpenBracket());
    EXPECT_EQ(ts[3].text, "1");
    EXPECT_EQ(ts[4].text, "-2.5e3");
    EXPECT_EQ(ts[5].text, "]");
    EXPECT_EQ(ts[6].text, ".5");
    EXPECT_EQ(ts[6].line, 3);
    EXPECT_EQ(tok.Loc(ts[4]).ToString(), "f:2:21");
}

TEST(Tokenizer, Numbers) {
    EXPECT_EQ(*ParseNumber("1"), 1.0);
    EXPECT_EQ(*ParseNumber("+2"), 2.0);
    EXPECT_EQ(*ParseNumber("-.5"), -0.5);
    EXPECT_EQ(*ParseNumber(".5"), 0.5);
    EXPECT_EQ(*ParseNumber("5."), 5.0);
    EXPECT_EQ(*ParseNumber("1e-3"), 1e-3);
    EXPECT_EQ(*ParseNumber("1E+3"), 1e3);
    EXPECT_EQ(*ParseNumber("1e-400"), 0.0);  // underflow is zero
    EXPECT_FALSE(ParseNumber("1e400"));      // overflow refused
    EXPECT_FALSE(ParseNumber("nan"));
    EXPECT_FALSE(ParseNumber("inf"));
    EXPECT_FALSE(ParseNumber("-inf"));
    EXPECT_FALSE(ParseNumber("1.2.3"));
    EXPECT_FALSE(ParseNumber("0x10"));
    EXPECT_FALSE(ParseNumber("Shape"));
    EXPECT_FALSE(ParseNumber(""));
}

TEST(FileLoc, Formatting) {
    EXPECT_EQ(FileLoc("a.pbrt", 3, 7).ToString(), "a.pbrt:3:7");
    EXPECT_EQ(FileLoc("a.pbrt", 0, 0).ToString(), "a.pbrt");
    EXPECT_STREQ(SceneError(FileLoc("a.pbrt", 3, 7), "boom").what(), "a.pbrt:3:7: error: boom");
    EXPECT_STREQ(SceneError(FileLoc("a.pbrt", 0, 0), "boom").what(), "a.pbrt: error: boom");
    EXPECT_EQ(SceneError(FileLoc("a.pbrt", 0, 0), "boom").Message(), "boom");
}

// ---------------------------------------------------------------- parameter lists
TEST(Parser, ParameterKindsAndBareValues) {
    SceneDescription s = Parse(R"(
Integrator "dms" "integer a" 3 "integer b" [ 1 -2 +3 ] "float c" -.25 "float d" [ 1e2 ]
  "bool e" true "bool f" [ "false" ] "string g" "x y" "rgb h" [ .1 .2 .3 ]
  "point3 i" [ 1 2 3 ] "vector j" [ 0 0 1 ] "normal k" [ 0 1 0 ] "point2 l" [ 1 2 ]
  "point m" [ 4 5 6 ] "blackbody n" 5000 "spectrum o" [ 400 0.5 700 0.5 ]
  "spectrum p" "stdillum-D65"
WorldBegin
)");
    const ParameterDictionary &p = s.integrator.parameters;
    EXPECT_EQ(s.integrator.name, "dms");
    EXPECT_EQ(p.GetOneInt("a", 0), 3);
    EXPECT_EQ(p.GetIntArray("b"), (std::vector<int>{1, -2, 3}));
    EXPECT_FLOAT_EQ(p.GetOneFloat("c", 0), -0.25f);
    EXPECT_FLOAT_EQ(p.GetOneFloat("d", 0), 100.f);
    EXPECT_TRUE(p.GetOneBool("e", false));
    EXPECT_FALSE(p.GetOneBool("f", true));
    EXPECT_EQ(p.GetOneString("g", ""), "x y");
    RGB h = p.GetOneRGB("h", RGB(0.f), SpectrumType::Albedo);
    EXPECT_FLOAT_EQ(h.g, 0.2f);
    ExpectVec(p.GetOnePoint3f("i", {}), Vec3f(1, 2, 3));
    EXPECT_EQ(p.TypeOf("j"), "vector3");
    ExpectVec(p.GetOneVector3f("j", {}), Vec3f(0, 0, 1));
    EXPECT_EQ(p.TypeOf("k"), "normal3");
    ExpectVec(p.GetOneNormal3f("k", {}), Vec3f(0, 1, 0));
    EXPECT_EQ(p.GetOnePoint2f("l", {0, 0})[1], 2.f);
    EXPECT_EQ(p.TypeOf("m"), "point3");
    EXPECT_EQ(p.GetPoint3fArray("m").size(), 1u);
    RGB n = p.GetOneRGB("n", RGB(0.f), SpectrumType::Illuminant);
    EXPECT_NEAR(Luminance(n), 1.f, 1e-4f);
    RGB o = p.GetOneRGB("o", RGB(0.f), SpectrumType::Albedo);
    EXPECT_NEAR(o.r, 0.5f, 1e-4f);
    EXPECT_NEAR(o.b, 0.5f, 1e-4f);
    RGB d65 = p.GetOneRGB("p", RGB(0.f), SpectrumType::Illuminant);
    EXPECT_NEAR(d65.r, 1.f, 1e-4f);
    EXPECT_NEAR(d65.g, 1.f, 1e-4f);
    EXPECT_NEAR(d65.b, 1.f, 1e-4f);
    EXPECT_TRUE(p.ReportUnused(false).empty());
    // Defaults for absent parameters; Loc() of an absent one is the entity's.
    EXPECT_EQ(p.GetOneInt("zz", 42), 42);
    EXPECT_EQ(p.Loc("zz").ToString(), "test.pbrt:2:1");
    EXPECT_EQ(p.Loc("c").ToString(), "test.pbrt:2:56");
}

TEST(ParameterDictionary, TypeAndCountErrorsAndUnused) {
    SceneDescription s = Parse(R"(Sampler "zsobol" "float pixelsamples" 16 "integer two" [1 2]
  "float neg" -1 "float big" 2 "rgb refl" [ 1.5 0.5 0.5 ] "spectrum odd" [ 400 1 500 ]
  "spectrum dec" [ 500 1 400 1 ] "spectrum name" "metal-Xx-eta" "integer huge" 100
WorldBegin)");
    const ParameterDictionary &p = s.sampler.parameters;
    auto msg = [&](auto f) {
        try {
            f();
        } catch (const SceneError &e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(msg([&] { p.GetOneInt("pixelsamples", 1); }),
              "test.pbrt:1:18: error: parameter \"pixelsamples\" must be of type \"integer\", not \"float\"");
    EXPECT_NE(msg([&] { p.GetOneInt("two", 1); }).find("expects 1 value, got 2"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetPositiveFloat("neg", 1); }).find("must be positive"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetFloatInRange("big", 0.5f, 0, 1); }).find("must be in [0, 1]"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetOneRGB("refl", RGB(0.f), SpectrumType::Albedo); }).find("[0, 1]"), std::string::npos);
    EXPECT_NO_THROW(p.GetOneRGB("refl", RGB(0.f), SpectrumType::Unbounded));
    EXPECT_NE(msg([&] { p.GetOneRGB("odd", RGB(0.f), SpectrumType::Unbounded); }).find("pairs"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetOneRGB("dec", RGB(0.f), SpectrumType::Unbounded); }).find("strictly increasing"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetOneRGB("name", RGB(0.f), SpectrumType::Unbounded); }).find("unknown named spectrum"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetOneRGB("pixelsamples", RGB(0.f), SpectrumType::Unbounded); }).find("must be a colour"), std::string::npos);
    EXPECT_NE(msg([&] { p.GetIntInRange("huge", 1, 1, 64); }).find("must be in [1, 64], got 100"), std::string::npos);
    // "huge" was read (marked used) even though it failed; "two" too. Nothing else is unused now?
    std::vector<std::string> w = p.ReportUnused(true, "Sampler \"zsobol\"");
    EXPECT_TRUE(w.empty()) << w.size();
    // A fresh dictionary reports its first unread parameter.
    SceneDescription s2 = Parse("Sampler \"halton\" \"integer pixelsamples\" 4 \"float jitter\" 1\nWorldBegin");
    s2.sampler.parameters.GetOneInt("pixelsamples", 1);
    EXPECT_EQ(msg([&] { s2.sampler.parameters.ReportUnused(false, "Sampler \"halton\""); }),
              "test.pbrt:1:43: error: unknown parameter \"float jitter\" for Sampler \"halton\"");
    std::vector<std::string> warn = s2.sampler.parameters.ReportUnused(true);
    ASSERT_EQ(warn.size(), 1u);
    EXPECT_EQ(warn[0], "test.pbrt:1:43: warning: unknown parameter \"float jitter\" (ignored)");
}

TEST(ParameterDictionary, Override) {
    SceneDescription s = Parse("Integrator \"dms\" \"integer envvpls\" 16 \"float vplclamp\" 0.1 "
                               "\"string profile\" \"dipole\" \"rgb tint\" [1 1 1]\nWorldBegin");
    ParameterDictionary p = s.integrator.parameters;
    p.Override("envvpls", "256");
    EXPECT_EQ(p.GetOneInt("envvpls", 0), 256);
    EXPECT_EQ(p.Loc("envvpls").ToString(), "--set");
    p.Override("vplclamp", "2");  // type from the existing parameter: float
    EXPECT_FLOAT_EQ(p.GetOneFloat("vplclamp", 0), 2.f);
    p.Override("profile", "better-dipole");
    EXPECT_EQ(p.GetOneString("profile", ""), "better-dipole");
    p.Override("tint", "0.1,0.2, 0.3");
    EXPECT_FLOAT_EQ(p.GetOneRGB("tint", RGB(0.f), SpectrumType::Unbounded).b, 0.3f);
    // Absent: inferred from the text.
    p.Override("newint", "7");
    EXPECT_EQ(p.TypeOf("newint"), "integer");
    p.Override("newfloat", "7.5");
    EXPECT_EQ(p.TypeOf("newfloat"), "float");
    p.Override("newbool", "true");
    EXPECT_EQ(p.TypeOf("newbool"), "bool");
    p.Override("newstr", "hello");
    EXPECT_EQ(p.TypeOf("newstr"), "string");
    EXPECT_THROW(p.Override("envvpls", "many"), std::invalid_argument);
    EXPECT_THROW(p.Override("envvpls", "1.5"), std::invalid_argument);
    EXPECT_THROW(p.Override("vplclamp", "nan"), std::invalid_argument);
    EXPECT_THROW(p.Override("vplclamp", "inf"), std::invalid_argument);
    EXPECT_THROW(p.Override("tint", "1 2"), std::invalid_argument);
    EXPECT_THROW(p.Override("newbool", "yes"), std::invalid_argument);
    EXPECT_THROW(p.Override("x", ""), std::invalid_argument);
    // Overridden parameters are unread again.
    EXPECT_EQ(p.ReportUnused(true).size(), 4u);  // newint, newfloat, newbool, newstr
}

// ---------------------------------------------------------------- directives
TEST(Parser, DefaultsWithoutOptionsBlock) {
    SceneDescription s = Parse("WorldBegin\nShape \"sphere\"\n");
    EXPECT_EQ(s.camera.name, "perspective");
    EXPECT_TRUE(s.camera.cameraFromWorld.IsIdentity());
    EXPECT_EQ(s.film.name, "rgb");
    EXPECT_EQ(s.sampler.name, "zsobol");
    EXPECT_EQ(s.integrator.name, "dms");
    EXPECT_EQ(s.filter.name, "gaussian");
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].name, "diffuse");
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_EQ(s.shapes[0].materialIndex, 0);
    EXPECT_EQ(s.shapes[0].areaLightIndex, -1);
    EXPECT_FALSE(s.shapes[0].reverseOrientation);
    EXPECT_EQ(s.baseDirectory, ".");
}

TEST(Parser, TransformDirectivesMatchHandComputedMatrices) {
    {
        SceneDescription s = Parse("WorldBegin\nTranslate 1 2 3\nScale 2 3 4\nShape \"sphere\"");
        const double m[4][4] = {{2, 0, 0, 1}, {0, 3, 0, 2}, {0, 0, 4, 3}, {0, 0, 0, 1}};
        ExpectMatrix(s.shapes[0].renderFromObject, m);
    }
    {
        SceneDescription s = Parse("WorldBegin\nRotate 90 0 0 1\nShape \"sphere\"");
        const double m[4][4] = {{0, -1, 0, 0}, {1, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
        ExpectMatrix(s.shapes[0].renderFromObject, m);
        ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(1, 0, 0)), Vec3f(0, 1, 0));
    }
    {  // Rotate about an unnormalised axis: 120 degrees about (1,1,1) permutes the axes.
        SceneDescription s = Parse("WorldBegin\nRotate 120 2 2 2\nShape \"sphere\"");
        ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(1, 0, 0)), Vec3f(0, 1, 0));
        ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(0, 1, 0)), Vec3f(0, 0, 1));
    }
    {  // Transform/ConcatTransform take column-major matrices (pbrt convention).
        SceneDescription s = Parse(
            "WorldBegin\nTransform [ 1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1 ]\n"
            "ConcatTransform [ 2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1 ]\nShape \"sphere\"");
        const double m[4][4] = {{2, 0, 0, 5}, {0, 2, 0, 6}, {0, 0, 2, 7}, {0, 0, 0, 1}};
        ExpectMatrix(s.shapes[0].renderFromObject, m);
    }
    {  // Transform replaces, Identity resets, bare 16 numbers accepted.
        SceneDescription s = Parse("WorldBegin\nTranslate 9 9 9\nTransform 1 0 0 0 0 1 0 0 0 0 1 0 1 0 0 1\n"
                                   "Shape \"sphere\"\nIdentity\nShape \"sphere\"");
        ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(1, 0, 0));
        EXPECT_TRUE(s.shapes[1].renderFromObject.IsIdentity());
    }
    {  // Order: the CTM post-multiplies (the last transform applies first to the object).
        SceneDescription s = Parse("WorldBegin\nTranslate 1 0 0\nRotate 90 0 0 1\nShape \"sphere\"");
        ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(1, 0, 0)), Vec3f(1, 1, 0));
    }
}

TEST(Parser, LookAtAndCamera) {
    SceneDescription s = Parse("LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 30\nWorldBegin");
    const Transform &c = s.camera.cameraFromWorld;
    // Camera space: +z is the viewing direction, +y up, the eye at the origin.
    ExpectVec(c.ApplyPoint(Vec3f(0, 0, -5)), Vec3f(0, 0, 0));
    ExpectVec(c.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 0, 5));
    ExpectVec(c.ApplyVector(Vec3f(0, 1, 0)), Vec3f(0, 1, 0));
    ExpectVec(c.ApplyVector(Vec3f(1, 0, 0)), Vec3f(1, 0, 0));  // pbrt: left-handed camera space
    // LookAt + Perspective: the look-at point projects to the image centre, a point at the edge
    // of the fov (tan(15 deg) * 5 above it) to y = 1.
    Transform proj = Transform::Perspective(30, 0.01f, 1000) * c;
    Vec3f center = proj.ApplyPoint(Vec3f(0, 0, 0));
    EXPECT_NEAR(center.x, 0, 1e-6);
    EXPECT_NEAR(center.y, 0, 1e-6);
    Vec3f edge = proj.ApplyPoint(Vec3f(0, float(5 * std::tan(15 * M_PI / 180)), 0));
    EXPECT_NEAR(edge.y, 1, 1e-5);
    EXPECT_EQ(s.camera.parameters.GetOneFloat("fov", 90), 30.f);
    EXPECT_EQ(s.camera.loc.ToString(), "test.pbrt:2:1");
}

TEST(Parser, CoordinateSystemsAndTransformBlocks) {
    SceneDescription s = Parse(R"(Translate 1 0 0
CoordinateSystem "a"
LookAt 0 0 0  0 0 1  0 1 0
Translate 0 0 3
Camera "perspective"
TransformBegin
  Translate 5 5 5
TransformEnd
WorldBegin
AttributeBegin
  CoordSysTransform "camera"
  Shape "sphere"
AttributeEnd
AttributeBegin
  CoordSysTransform "a"
  Shape "sphere"
AttributeEnd
AttributeBegin
  Translate 4 4 4
  CoordinateSystem "b"
AttributeEnd
CoordSysTransform "b"
Shape "sphere"
CoordSysTransform "world"
Shape "sphere"
)");
    ASSERT_EQ(s.shapes.size(), 4u);
    // "camera" = world-from-camera: the camera origin maps to the eye position in world space.
    Transform wfc = s.camera.cameraFromWorld.Inverse();
    ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), wfc.ApplyPoint(Vec3f(0, 0, 0)));
    ExpectVec(s.shapes[1].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(1, 0, 0));
    ExpectVec(s.shapes[2].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(4, 4, 4));
    EXPECT_TRUE(s.shapes[3].renderFromObject.IsIdentity());
    // cameraFromWorld = Translate(1,0,0) * LookAt(identity here) * Translate(0,0,3); the
    // TransformBegin/End block after the Camera directive does not affect it.
    ExpectVec(s.camera.cameraFromWorld.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(1, 0, 3));
    ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(-1, 0, -3));
}

TEST(Parser, GraphicsStateMaterialsLightsAndAttributes) {
    SceneDescription s = Parse(R"(WorldBegin
MakeNamedMaterial "red" "string type" "diffuse" "rgb reflectance" [ 0.8 0.1 0.1 ]
Shape "sphere"
AttributeBegin
  Material "subsurface" "string name" "Skin1"
  AreaLightSource "diffuse" "rgb L" [ 2 2 2 ]
  ReverseOrientation
  Translate 0 1 0
  LightSource "point" "rgb I" [ 1 1 1 ]
  Shape "sphere"
  AttributeBegin
    NamedMaterial "red"
    Shape "sphere"
  AttributeEnd
  Shape "sphere"
AttributeEnd
Shape "sphere"
)");
    ASSERT_EQ(s.shapes.size(), 5u);
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[1].name, "subsurface");
    EXPECT_EQ(s.materials[1].parameters.GetOneString("name", ""), "Skin1");
    ASSERT_EQ(s.namedMaterials.count("red"), 1u);
    EXPECT_EQ(s.namedMaterials.at("red").parameters.GetOneString("type", ""), "diffuse");
    ASSERT_EQ(s.areaLights.size(), 1u);
    ASSERT_EQ(s.lights.size(), 1u);
    ExpectVec(s.lights[0].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 1, 0));
    // before the block: default material, no area light
    EXPECT_EQ(s.shapes[0].materialIndex, 0);
    EXPECT_EQ(s.shapes[0].areaLightIndex, -1);
    // inside: the subsurface material, the area light, reversed orientation, translated
    EXPECT_EQ(s.shapes[1].materialIndex, 1);
    EXPECT_EQ(s.shapes[1].areaLightIndex, 0);
    EXPECT_TRUE(s.shapes[1].reverseOrientation);
    ExpectVec(s.shapes[1].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 1, 0));
    // nested: named material replaces the indexed one
    EXPECT_EQ(s.shapes[2].materialIndex, -1);
    EXPECT_EQ(s.shapes[2].namedMaterial, "red");
    EXPECT_EQ(s.shapes[2].areaLightIndex, 0);
    // after the nested block: restored
    EXPECT_EQ(s.shapes[3].materialIndex, 1);
    EXPECT_TRUE(s.shapes[3].namedMaterial.empty());
    // after the outer block: everything restored
    EXPECT_EQ(s.shapes[4].materialIndex, 0);
    EXPECT_EQ(s.shapes[4].areaLightIndex, -1);
    EXPECT_FALSE(s.shapes[4].reverseOrientation);
    EXPECT_TRUE(s.shapes[4].renderFromObject.IsIdentity());
}

TEST(Parser, ObjectInstancing) {
    SceneDescription s = Parse(R"(WorldBegin
ObjectBegin "statue"
  Shape "sphere" "float radius" 2
  Translate 0 0 1
  Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0]
ObjectEnd
Shape "sphere"
AttributeBegin
  Translate 10 0 0
  ObjectInstance "statue"
AttributeEnd
ObjectInstance "statue"
)");
    EXPECT_EQ(s.shapes.size(), 1u);  // the definition's shapes are not world shapes
    ASSERT_EQ(s.instanceDefinitions.count("statue"), 1u);
    const InstanceDefinition &d = s.instanceDefinitions.at("statue");
    ASSERT_EQ(d.shapes.size(), 2u);
    ExpectVec(d.shapes[1].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 0, 1));
    ASSERT_EQ(s.instanceUses.size(), 2u);
    ExpectVec(s.instanceUses[0].renderFromInstance.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(10, 0, 0));
    EXPECT_TRUE(s.instanceUses[1].renderFromInstance.IsIdentity());
    // ObjectEnd restored the CTM: the world shape after it is untransformed.
    EXPECT_TRUE(s.shapes[0].renderFromObject.IsIdentity());
}

TEST(Parser, ShapesTrianglemeshBilinearSphere) {
    SceneDescription s = Parse(R"(WorldBegin
Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0]
Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0 1 1 0] "integer indices" [0 1 2 2 1 3]
  "normal N" [0 0 1 0 0 1 0 0 1 0 0 1] "point2 uv" [0 0 1 0 0 1 1 1]
Shape "bilinearmesh" "point3 P" [0 0 0 1 0 0 0 1 0 1 1 0]
Shape "sphere" "float radius" 2.5
)");
    ASSERT_EQ(s.shapes.size(), 4u);
    const TriangleMesh &t0 = *s.shapes[0].mesh;
    EXPECT_EQ(t0.indices, (std::vector<uint32_t>{0, 1, 2}));  // implicit indices for 3 points
    const TriangleMesh &t1 = *s.shapes[1].mesh;
    EXPECT_EQ(t1.TriangleCount(), 2u);
    EXPECT_EQ(t1.n.size(), 4u);
    EXPECT_EQ(t1.uv.size(), 4u);
    EXPECT_EQ(t1.uv[3][0], 1.f);
    // bilinear patch p00 p10 p01 p11 -> (p00 p10 p11), (p00 p11 p01): both facing +z like the
    // patch's dpdu x dpdv.
    const TriangleMesh &b = *s.shapes[2].mesh;
    EXPECT_EQ(b.indices, (std::vector<uint32_t>{0, 1, 3, 0, 3, 2}));
    for (size_t t = 0; t < 2; ++t) {
        Vec3f p0 = b.p[b.indices[3 * t]], p1 = b.p[b.indices[3 * t + 1]], p2 = b.p[b.indices[3 * t + 2]];
        EXPECT_GT(Cross(p1 - p0, p2 - p0).z, 0.f);
    }
    // sphere: documented count, all vertices on the sphere, outward triangles, area close to 4 pi r^2
    const TriangleMesh &sp = *s.shapes[3].mesh;
    EXPECT_EQ(sp.TriangleCount(), 16128u);
    EXPECT_EQ(sp.p.size(), 8129u);  // 63 rings of 129 (the seam doubled for uv) + 2 poles
    ASSERT_EQ(sp.uv.size(), sp.p.size());
    double area = 0;
    for (size_t t = 0; t < sp.TriangleCount(); ++t) {
        Vec3f p0 = sp.p[sp.indices[3 * t]], p1 = sp.p[sp.indices[3 * t + 1]], p2 = sp.p[sp.indices[3 * t + 2]];
        Vec3f n = Cross(p1 - p0, p2 - p0);
        EXPECT_GT(Dot(n, p0 + p1 + p2), 0.f) << "triangle " << t << " faces inwards";
        area += 0.5 * Length(n);
    }
    for (const Vec3f &p : sp.p) EXPECT_NEAR(Length(p), 2.5f, 1e-5f);
    const double exact = 4 * M_PI * 2.5 * 2.5;
    EXPECT_LT(area, exact);
    EXPECT_GT(area, exact * 0.998);  // inscribed: slightly smaller
    ASSERT_EQ(sp.n.size(), sp.p.size());
    ExpectVec(sp.n[0], Vec3f(0, 0, 1));
}

TEST(Parser, DegenerateTrianglesSkippedWithWarning) {
    std::vector<std::string> seen;
    ParseOptions o;
    o.warning = [&](const std::string &w) { seen.push_back(w); };
    SceneDescription s = Parse(R"(WorldBegin
Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0 2 0 0]
  "integer indices" [0 1 2  0 1 3  1 1 2  0 2 1]
)", o);
    ASSERT_EQ(s.shapes.size(), 1u);
    EXPECT_EQ(s.shapes[0].mesh->indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 1}));
    EXPECT_EQ(s.degenerateTrianglesSkipped, 2u);
    ASSERT_EQ(seen.size(), 1u);
    EXPECT_EQ(seen[0], "test.pbrt:2:1: warning: Shape \"trianglemesh\": skipped 2 degenerate (zero-area) triangles");
    EXPECT_EQ(s.warnings, seen);
}

TEST(Parser, PermissiveShapeParameters) {
    ParseOptions o;
    o.permissive = true;
    SceneDescription s = Parse("WorldBegin\nShape \"sphere\" \"float zmin\" -0.5\n", o);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("warning: unknown parameter \"float zmin\" for Shape \"sphere\""),
              std::string::npos);
    EXPECT_NE(ParseError("WorldBegin\nShape \"sphere\" \"float zmin\" -0.5\n").find("error: unknown parameter"),
              std::string::npos);
}

TEST(Parser, RefusesAbsurdParameterSizes) {
    ParseOptions o;
    o.maxParameterValues = 8;
    std::string e = ParseError("WorldBegin\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n", o);
    EXPECT_NE(e.find("test.pbrt:2:22: error: Shape \"trianglemesh\": parameter \"point3 P\" has more "
                     "than 8 values (it would need more than 72 bytes of memory); refusing"),
              std::string::npos)
        << e;
    // The default limit (1e8 values) is documented; the message gives the memory it would need.
    EXPECT_EQ(ParseOptions().maxParameterValues, 100000000u);
}

TEST(Parser, SharedMeshesAndTotalTriangleLimit) {
    SceneDescription s = Parse("WorldBegin\nShape \"sphere\"\nShape \"sphere\" \"float radius\" 1\n"
                               "Shape \"sphere\" \"float radius\" 2\n");
    ASSERT_EQ(s.shapes.size(), 3u);
    EXPECT_EQ(s.shapes[0].mesh, s.shapes[1].mesh);  // same radius: one shared mesh
    EXPECT_NE(s.shapes[0].mesh, s.shapes[2].mesh);
    ParseOptions o;
    o.maxTotalTriangles = 20000;  // one sphere (16128) fits, two distinct ones do not
    EXPECT_NO_THROW(Parse("WorldBegin\nShape \"sphere\"\nShape \"sphere\"\n", o));
    std::string e = ParseError("WorldBegin\nShape \"sphere\"\nShape \"sphere\" \"float radius\" 3\n", o);
    EXPECT_EQ(e.rfind("test.pbrt:3:1: error: the scene's meshes have more than 20000 triangles (32256 with "
                      "this Shape; about 1.2 MB of memory); refusing", 0), 0u) << e;
}

TEST(Parser, IncludeRelativePathsAndPlyRelativeToIncludingFile) {
    SceneDescription s = ParseSceneFile(kTestDir + "/scenes/include_main.pbrt");
    ASSERT_EQ(s.shapes.size(), 2u);
    EXPECT_EQ(s.shapes[0].name, "plymesh");
    EXPECT_EQ(s.shapes[0].mesh->TriangleCount(), 2u);
    ExpectVec(s.shapes[0].renderFromObject.ApplyPoint(Vec3f(0, 0, 0)), Vec3f(0, 0, 5));
    EXPECT_EQ(s.shapes[0].materialIndex, 1);
    EXPECT_EQ(s.shapes[1].materialIndex, 0);  // the included AttributeEnd restored it
    ASSERT_EQ(s.files.size(), 2u);
    EXPECT_NE(s.files[1].find("inc/part.pbrt"), std::string::npos);
    EXPECT_EQ(s.shapes[0].loc.filename, s.files[1]);
    EXPECT_EQ(s.shapes[0].loc.line, 4);
}

TEST(Parser, AllDirectivesScene) {
    SceneDescription s = ParseSceneFile(kTestDir + "/scenes/all_directives.pbrt");
    EXPECT_EQ(s.camera.parameters.GetOneFloat("fov", 0), 45.f);
    EXPECT_TRUE(s.camera.cameraFromWorld.SwapsHandedness());  // Scale -1 1 1 before LookAt
    EXPECT_EQ(s.film.parameters.GetOneInt("xresolution", 0), 64);
    EXPECT_EQ(s.sampler.parameters.GetOneInt("pixelsamples", 0), 4);
    EXPECT_EQ(s.integrator.parameters.GetOneInt("envvpls", 0), 16);
    EXPECT_EQ(s.filter.name, "box");
    EXPECT_EQ(s.lights.size(), 3u);
    EXPECT_EQ(s.areaLights.size(), 1u);
    EXPECT_EQ(s.namedMaterials.size(), 2u);
    EXPECT_EQ(s.materials.size(), 3u);  // default, dielectric, the Imported file's diffuse
    EXPECT_EQ(s.shapes.size(), 4u);     // bilinear, trianglemesh, sphere, imported plymesh
    EXPECT_EQ(s.instanceDefinitions.at("statue").shapes.size(), 1u);
    EXPECT_EQ(s.instanceUses.size(), 2u);
    EXPECT_TRUE(s.shapes[0].reverseOrientation);
    EXPECT_EQ(s.shapes[0].areaLightIndex, 0);
    RGB l = s.lights[1].parameters.GetOneRGB("L", RGB(0.f), SpectrumType::Illuminant);
    EXPECT_NEAR(Luminance(l), 1.f, 1e-4f);
    EXPECT_TRUE(s.warnings.empty());
}

TEST(Parser, ErrorLocationsInStrings) {
    EXPECT_EQ(ParseError("WorldBegin\n  Foo\n"), "test.pbrt:2:3: error: unknown directive \"Foo\"");
    EXPECT_EQ(ParseError("WorldBegin\nAttributeBegin\n"),
              "test.pbrt:2:1: error: AttributeBegin without matching AttributeEnd");
    EXPECT_EQ(ParseError("Camera \"perspective\"\n"), "test.pbrt: error: the scene has no WorldBegin");
    EXPECT_EQ(ParseError("WorldBegin\nTranslate 1 2\n"),
              "test.pbrt:3:1: error: Translate: unexpected end of file, expected a number");
}

// Every tests/bad_input/*.pbrt fails with the message in its "# expect:" line at the location
// in its "# at:" line ("L:C" in the same file, "other:L:C", or a bare file name).
TEST(BadInput, EveryCaseGivesItsMessageAtItsLocation) {
    const fs::path dir = fs::path(kTestDir) / "bad_input";
    int cases = 0;
    for (const auto &entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() != ".pbrt") continue;
        ++cases;
        const std::string path = entry.path().string();
        std::ifstream in(path, std::ios::binary);
        std::string expect, at, stage = "parse", line;
        while (std::getline(in, line)) {
            if (line.rfind("# expect: ", 0) == 0) expect = line.substr(10);
            else if (line.rfind("# at: ", 0) == 0) at = line.substr(6);
            else if (line.rfind("# stage: ", 0) == 0) stage = line.substr(9);
            else if (!line.empty() && line[0] != '#') break;
        }
        if (stage != "parse") continue;  // an error the host (Create) or dms_render reports
        ASSERT_FALSE(expect.empty()) << path << " has no \"# expect:\" line";
        std::string prefix;
        if (!at.empty()) {
            bool sameFile = std::isdigit((unsigned char)at[0]);
            prefix = sameFile ? path + ":" + at : (dir / at).string();
            if (!sameFile && at.find(':') != std::string::npos)
                prefix = (dir / at.substr(0, at.find(':'))).string() + at.substr(at.find(':'));
            prefix += ": error: ";
        }
        try {
            ParseSceneFile(path);
            ADD_FAILURE() << path << ": parsed without error";
        } catch (const SceneError &e) {
            std::string what = e.what();
            EXPECT_NE(what.find(expect), std::string::npos) << path << "\n  got: " << what;
            if (!prefix.empty()) {
                EXPECT_EQ(what.rfind(prefix, 0), 0u) << path << "\n  got: " << what
                                                     << "\n  want prefix: " << prefix;
            }
            EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
        } catch (const std::exception &e) {
            ADD_FAILURE() << path << ": not a SceneError: " << e.what();
        }
    }
    EXPECT_GE(cases, 80);
}

TEST(BadInput, MissingAndUnreadableFiles) {
    try {
        ParseSceneFile(kTestDir + "/bad_input/no_such_scene.pbrt");
        FAIL();
    } catch (const SceneError &e) {
        EXPECT_EQ(std::string(e.what()),
                  kTestDir + "/bad_input/no_such_scene.pbrt: error: cannot open scene file: no such file");
    }
    try {
        ParseSceneFile(kTestDir + "/bad_input");
        FAIL();
    } catch (const SceneError &e) {
        EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
    }
    try {
        ParseSceneFile("/dev/zero");
        FAIL();
    } catch (const SceneError &e) {
        EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos);
    }
    ParseOptions o;
    o.maxFileBytes = 10;
    try {
        ParseSceneFile(kTestDir + "/scenes/include_main.pbrt", o);
        FAIL();
    } catch (const SceneError &e) {
        EXPECT_NE(std::string(e.what()).find("more than the limit of 10 bytes"), std::string::npos);
    }
}

// Random garbage and mutations of a valid scene never crash: they parse or throw SceneError.
TEST(BadInput, MutatedScenesThrowOnlySceneErrors) {
    std::ifstream in(kTestDir + "/scenes/all_directives.pbrt");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string base = ss.str();
    uint64_t state = 12345;
    auto rnd = [&]() {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return uint32_t(state >> 33);
    };
    const char alphabet[] = "[]\"# \n0123456789.-eAbS\\";
    for (int iter = 0; iter < 2000; ++iter) {
        std::string text = base;
        int edits = 1 + int(rnd() % 4);
        for (int k = 0; k < edits; ++k) {
            size_t pos = rnd() % text.size();
            switch (rnd() % 3) {
            case 0: text[pos] = alphabet[rnd() % (sizeof(alphabet) - 1)]; break;
            case 1: text.erase(pos, 1 + rnd() % 8); break;
            default: text.insert(pos, 1, alphabet[rnd() % (sizeof(alphabet) - 1)]); break;
            }
        }
        try {
            ParseSceneString(text, kTestDir + "/scenes/mutated.pbrt");
        } catch (const SceneError &) {
        } catch (const std::exception &e) {
            ADD_FAILURE() << "iteration " << iter << ": unexpected exception " << e.what();
        }
    }
}

// The public pbrt-v4 scenes under DMS_SHARED_DATA_DIR parse (or fail with the documented refusal).
TEST(SharedScenes, CornellBoxScenesParse) {
    if (dms_test::SharedData("scenes/cornell_box_sss_blocks.pbrt").empty())
        GTEST_SKIP() << dms_test::SharedDataMissing("scenes/cornell_box_sss_blocks.pbrt");
    const fs::path dir = dms_test::SharedDataDir() / "scenes";
    SceneDescription s = ParseSceneFile((dir / "cornell_box_sss_blocks.pbrt").string());
    EXPECT_EQ(s.shapes.size(), 5u);
    EXPECT_EQ(s.areaLights.size(), 1u);
    RGB white = s.materials[2].parameters.GetOneRGB("reflectance", RGB(0.f), SpectrumType::Albedo);
    EXPECT_GT(white.r, 0.6f);
    EXPECT_LT(white.r, 0.85f);
    RGB green = s.materials[3].parameters.GetOneRGB("reflectance", RGB(0.f), SpectrumType::Albedo);
    EXPECT_GT(green.g, 2 * green.r);
    RGB red = s.materials[4].parameters.GetOneRGB("reflectance", RGB(0.f), SpectrumType::Albedo);
    EXPECT_GT(red.r, 3 * red.g);
    RGB l = s.areaLights[0].parameters.GetOneRGB("L", RGB(0.f), SpectrumType::Illuminant);
    EXPECT_NEAR(Luminance(l), 1.f, 1e-4f);
    EXPECT_GT(l.r, l.b);  // the Cornell light is warm
    if (fs::exists(dir / "../meshes/stanford_dragon_100k.ply")) {
        SceneDescription d = ParseSceneFile((dir / "cornell_box_sss_dragon.pbrt").string());
        size_t tris = 0;
        for (const auto &sh : d.shapes) tris += sh.mesh->TriangleCount();
        EXPECT_GT(tris, 99000u);
    }
    // pbrt-v4-scenes' head (textures) parses; without its assets it stops at the missing mesh.
    const fs::path head = dir / "pbrt-v4-scenes/head/head.pbrt";
    if (fs::exists(head) && !fs::exists(head.parent_path() / "geometry" / "head.ply")) {
        try {
            ParseSceneFile(head.string());
            ADD_FAILURE();
        } catch (const SceneError &e) {
            EXPECT_NE(std::string(e.what()).find("head.ply"), std::string::npos) << e.what();
            EXPECT_EQ(std::string(e.what()).find("Texture"), std::string::npos) << e.what();
        }
    } else if (fs::exists(head)) {
        EXPECT_NO_THROW(ParseSceneFile(head.string()));
    }
}
