// The scene in Radiance's own scene description, so that the same rooms and
// sensors can be computed by Radiance (`oconv`, `rtrace -I`) beside radsim.
//
// Mapping (Radiance reference manual, "Materials"):
//   reflecting material  -> `plastic` with the diffuse reflectance, no specularity
//                           (one-sided: mixed with black behind, see below);
//   emitting material    -> `light` with radiance L = M / pi per channel.
// Radiance's `light` does not reflect: an emitter that also reflects in radsim
// has no exact counterpart, so callers compare scenes whose emitters have
// reflectance 0 (see `radsim bench effort`). Radiance's plastic reflects from
// both sides; radsim's one-sided surfaces are black from behind, written as a
// `mixfunc` of the plastic and black on the sign of Rdot. A two-sided emitter
// has no counterpart (Radiance's light is one-sided, as radsim's default) and
// is written one-sided. Glazing is a `BRTDfunc`: the pane's diffuse
// reflectance on both faces, and clear glass's specular transmittance as a
// function of incidence (core/glazing.h, in a .cal file beside the .rad,
// named by its absolute path) or diffusing glass's diffuse transmittance.
// Luminaires are small spheres of `light` (a thousandth of the scene's
// size) whose `brightdata` tabulates their intensity on a 1 degree grid; the
// sky is a `glow` of radsim's own distribution (a `brightfunc`), sky and
// ground, with the sun as a `light` of the 0.533 degree disc, as gensky
// writes it. The .cal and .dat files are written beside the .rad.
#pragma once
#include <string>

#include "core/scene.h"

namespace radsim {

// Writes `scene` (materials and polygons, metres) as a Radiance .rad file.
void write_radiance_scene(const Scene& scene, const std::string& path);

// Writes every sensor point as an `rtrace` input line "x y z nx ny nz", in the
// order of sensors.csv.
void write_radiance_sensors(const Scene& scene, const std::string& path);

}  // namespace radsim
