// dms_pbrt/color.h: spectra -> linear sRGB (the renderer is RGB; scene files may give spectra).
//
// Colour matching: the CIE 1931 2-degree standard observer, evaluated with the multi-lobe
// piecewise-Gaussian fit of Wyman, Sloan and Shirley, "Simple Analytic Approximations to the CIE
// XYZ Color Matching Functions", JCGT 2(2), 2013 (their eq. 2/3 coefficients). Spectra are
// integrated from 360 to 830 nm in 1 nm steps (trapezoidal rule over the piecewise-linear data).
// XYZ -> linear sRGB uses the IEC 61966-2-1 (Rec. 709 primaries, D65 white) matrix.
//
// How a spectrum s(lambda) becomes RGB depends on what it describes (SpectrumType):
//  - Albedo / Unbounded (reflectances, eta, sigma...): s is seen under the sRGB white (CIE D65,
//    here approximated by its tabulated 10 nm values): XYZ = int cmf * s * D65 / int y * D65,
//    so a constant spectrum c maps to (c, c, c). Albedo results must lie in [0, 1].
//  - Illuminant (emission): XYZ = int cmf * s, then scaled to luminance Y = 1, as pbrt-v4's
//    lights divide their spectrum by its photometric value before applying "scale". An "rgb"
//    illuminant is passed through unchanged (pbrt-v4's RGBIlluminantSpectrum has luminance
//    Y(rgb) with rgb (1,1,1) -> 1 nit).
// Blackbody spectra are normalised to peak 1 at Wien's wavelength (as pbrt-v4's BlackbodySpectrum)
// before the above.
// The computed sRGB white (D65 through the fitted CMFs and the matrix) is off (1,1,1) by ~1%
// because the CMFs are a fit; every result is divided channel-wise by it, so a constant albedo
// spectrum gives exactly equal RGB and a D65 illuminant gives exactly (1,1,1).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <dms/spectrum.h>

namespace dms::pbrt {

/// What a spectral parameter describes; decides normalisation and range checks.
enum class SpectrumType {
    Albedo,      ///< reflectance-like, must be in [0, 1]
    Unbounded,   ///< any non-negative quantity (eta, sigma_a, ...)
    Illuminant,  ///< emitted radiance: normalised to luminance 1
};

/// CIE 1931 2-degree colour matching functions (xbar, ybar, zbar) at `lambdaNm` (nanometres),
/// from the Wyman-Sloan-Shirley 2013 multi-lobe fit (max error vs the tabulated CMFs ~1%).
std::array<double, 3> CieCmf(double lambdaNm);

/// XYZ (Y = luminance) -> linear sRGB (Rec. 709 primaries, D65 white). Not clamped.
RGB XyzToLinearSrgb(const std::array<double, 3> &xyz);
/// Linear sRGB -> XYZ (the inverse matrix).
std::array<double, 3> LinearSrgbToXyz(RGB rgb);

/// Planck's law: spectral radiance of a black body at `temperatureK` kelvin and wavelength
/// `lambdaNm`, in W / (m^2 sr m). 0 for non-positive temperature.
double PlanckRadiance(double lambdaNm, double temperatureK);

/// A piecewise-linear spectrum: strictly increasing wavelengths (nm) with values; 0 outside.
struct PiecewiseLinearSpectrum {
    std::vector<double> lambda;  ///< nm, strictly increasing
    std::vector<double> value;   ///< same size as lambda
    double operator()(double lambdaNm) const;
    /// Builds one from interleaved (lambda, value) pairs; std::nullopt (with *why) if the count
    /// is odd/zero, wavelengths are not strictly increasing, or anything is not finite.
    static std::optional<PiecewiseLinearSpectrum> FromInterleaved(const std::vector<double> &pairs,
                                                                 std::string *why);
};

/// Converts a spectrum to linear sRGB as described at the top of this file.
RGB SpectrumToRgb(const PiecewiseLinearSpectrum &s, SpectrumType type);
/// Blackbody at `temperatureK`, normalised to peak 1 (Wien's wavelength), then as SpectrumToRgb.
/// For Illuminant the result has luminance 1. Requires temperatureK > 0.
RGB BlackbodyToRgb(double temperatureK, SpectrumType type);
/// An "rgb" value for `type`: returned unchanged (Albedo range checking is the caller's).
inline RGB RgbToRgb(RGB rgb, SpectrumType) { return rgb; }

/// pbrt-v4 named spectra this host knows: "stdillum-D65" (CIE table, 10 nm), "stdillum-A" (CIE
/// formula), "glass-BK7" (refractive index, Schott Sellmeier formula); std::nullopt otherwise.
/// (No scene in data/ uses named spectra; metal eta/k tables are not included.)
std::optional<PiecewiseLinearSpectrum> NamedSpectrum(const std::string &name);
/// Names NamedSpectrum() accepts (for error messages and docs).
std::vector<std::string> NamedSpectrumNames();

}  // namespace dms::pbrt
