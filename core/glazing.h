// Clear glazing: the transmittance of a glass pane at an angle of incidence,
// from its normal transmittance. A pane is a slab of index 1.52 between air:
// Fresnel's reflectances R_s, R_p at each face, internal transmittance a
// along the refracted path (a_0^{1/cos θ_t}), and the multiple reflections
// between the faces summed, per polarisation (Born & Wolf, "Principles of
// Optics", §1.5; Rubin 1985, "Optical properties of soda lime silica
// glasses"):  τ = ½ Σ_{s,p} (1 - R)² a / (1 - R² a²),  a_0 fitted so that
// τ(0) is the given normal transmittance.
#pragma once
#include "core/vec.h"

namespace radsim {

constexpr double kGlassIndex = 1.52;  // soda-lime float glass

// Transmittance at incidence cos θ (of either side) of a pane whose normal
// transmittance is tau_n. Above the index's lossless limit 2n/(n²+1) = 0.918
// (coated glass) the lossless pane's curve is scaled to tau_n.
double clear_glass_transmittance(double tau_n, double cos_theta);
// The pane's constants for that curve: a_0, and the scale of a coated
// pane's (1 where tau_n is below the lossless limit).
struct GlassSlab {
    double a0 = 1, scale = 1;
};
GlassSlab clear_glass_slab(double tau_n);
Rgb clear_glass_transmittance(const Rgb& tau_n, double cos_theta);
// The pane's hemispherical (diffuse) transmittance, 2 ∫ τ(θ) cos θ sin θ dθ.
double clear_glass_hemispherical(double tau_n);

}  // namespace radsim
