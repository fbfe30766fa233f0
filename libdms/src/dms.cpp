// The front door: dispatch on the method's options type.
#include <dms/dms.h>

#include <stdexcept>

namespace dms {

namespace {

template <class... F>
struct Overloaded : F... {
    using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

Method MethodOf(const MethodOptions &options) {
    return std::visit(Overloaded{[](const DualMatrixOptions &) { return Method::DualMatrix; },
                                 [](const JensenBuhlerOptions &) { return Method::JensenBuhler; },
                                 [](const ArbreeOptions &) { return Method::Arbree; },
                                 [](const ReferenceOptions &) { return Method::Reference; }},
                      options);
}

MethodOptions DefaultOptions(Method method) {
    switch (method) {
    case Method::DualMatrix: return DualMatrixOptions{};
    case Method::JensenBuhler: return JensenBuhlerOptions{};
    case Method::Arbree: return ArbreeOptions{};
    case Method::Reference: return ReferenceOptions{};
    }
    throw std::invalid_argument("dms::DefaultOptions: unknown method");
}

Result Render(const SceneInput &scene, const CommonOptions &common, const MethodOptions &options) {
    return std::visit(
        Overloaded{
            [&](const DualMatrixOptions &o) { return RenderDualMatrix(scene, common, o); },
            [&](const JensenBuhlerOptions &o) { return RenderJensenBuhler(scene, common, o); },
            [&](const ArbreeOptions &o) { return RenderArbree(scene, common, o); },
            [&](const ReferenceOptions &) { return RenderReference(scene, common); }},
        options);
}

Result Render(const SceneInput &scene, const CommonOptions &common, const MethodOptions &options,
              const SurfaceSampleSet &samples) {
    return std::visit(
        Overloaded{[&](const DualMatrixOptions &o) {
                       return RenderDualMatrix(scene, common, o, samples);
                   },
                   [&](const JensenBuhlerOptions &o) {
                       return RenderJensenBuhler(scene, common, o, samples);
                   },
                   [&](const ArbreeOptions &o) { return RenderArbree(scene, common, o, samples); },
                   [&](const ReferenceOptions &) {
                       return RenderReference(scene, common, samples);
                   }},
        options);
}

}  // namespace dms
