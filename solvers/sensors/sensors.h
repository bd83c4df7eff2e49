// Irradiance at free-floating sensor points (interface.md, sensors.csv):
// direct light from the emitters by the closed-form point-to-polygon factor
// times a visibility fraction, plus the light reflected by the patches,
// gathered with cosine-distributed rays into the radiosity solution (or, where
// nothing can occlude, summed exactly with the point-to-patch factors). Under
// a sky, gather rays that leave the scene see it (core/sky.h): the sky's light
// is counted with the reflected part, as sensors.csv's lux_direct is the
// emitters', luminaires' and sun's.
//
// A patch's radiosity is its mean. Seen from close by (a sensor at the foot
// of a wall or of a block) that mean is the wrong value for the part of the
// patch the sensor sees, so gather rays that hit a patch within about its own
// size take the reflected light at the hit point itself, one bounce further
// (a final gather of two or three levels whose last uses the patches' means;
// SensorOptions::near_field; the test APointAtTheFootOfABlockAgreesWithPathTracing
// holds a floor sensor 0.1 mm from the Cornell box's short block to 2%).
#pragma once
#include <vector>

#include "core/scene.h"
#include "core/sky.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/point_lights.h"
#include "solvers/radiosity/radiosity_solver.h"

namespace radsim {

struct SensorOptions {
    // Gather rays per point where the patches can occlude one another: a
    // first round of gather_rays over the hemisphere's strata, then rounds of
    // as many, given to the strata that vary most, while the gathered part's
    // standard error (stratified_gather.h) exceeds gather_rel_error of the
    // point's irradiance, up to max_gather_rays.
    int gather_rays = 2048;
    double gather_rel_error = 0.003;
    int max_gather_rays = 32768;
    // Shadow rays per emitter region (x2), then per patch where those disagree
    // or all come back blocked (DirectLight::confirm_hidden: a sliver of a
    // lamp seen past an edge can be all the direct light a point gets, and
    // rays spread over the whole lamp miss it).
    int visibility_rays = 128;
    // In a penumbra, the visible part of each emitter patch to
    // gather_rel_error by independent replicates, up to this many rays
    // (direct_light.h: PenumbraTarget; with gather_rel_error 0, visibility_rays
    // per patch).
    int max_visibility_rays = 16384;
    uint64_t seed = 1;
    bool shaft_culling =
        true;  // no shadow rays where nothing enters a point's shaft to a luminaire
    // Gather hits closer than near_field x the size (sqrt of the area) of the
    // patch they hit take the reflected radiosity at the hit point itself (a
    // light sample and near_field_rays rays one bounce further) instead of the
    // patch's mean; 0 turns it off.
    double near_field = 1.0;
    int near_field_rays = 4;
    // Levels: a secondary ray that lands in its own patch's near field goes
    // one level further while below this (the floor at the foot of a block:
    // floor and block face are each in the other's near field).
    int near_field_depth = 2;
};

struct SensorReading {
    Rgb direct, indirect;
    // Of `indirect`, the sky seen straight from the point above the
    // horizon, through openings and clear glazing (its transmittance
    // applied): the sky component of CIE 171:2006 (the ground and every
    // surface, outside or in, are the rest).
    Rgb sky;
    // The gather's standard error of the reflected part's luminance (Y,
    // W/m^2); 0 where that part is the exact sum over the patches.
    double std_error = 0;
    // The direct light's, from its visibility in a penumbra (Y, W/m^2; 0
    // where nothing is in part hidden); the error estimate adds the two.
    double direct_std_error = 0;
    // Most of what its first gather rays met (a quarter of them at least) was
    // the backs of one-sided surfaces: the point is
    // inside a solid (a table, a wall) or outside a closed building
    // (sensors.csv status "inside"; left out of Emin, Eavg and U0).
    bool inside = false;
    // The first round of gather rays (none where the exact sum was taken):
    // how many there were, how many met a surface, how many of those met the
    // back of a one-sided surface, and the material met most among the backs
    // (-1: none).
    uint32_t first_rays = 0, first_hits = 0, first_backs = 0;
    int back_material = -1;
    // A fifth or more of what the point sees (and a twentieth of its rays) is
    // back faces, and it is not `inside`: a surface it looks at is wound the
    // wrong way (issue 16; the solve warns with the material's name).
    bool faces_backs() const {
        return !inside && first_backs > 0 && 5 * uint64_t(first_backs) >= first_hits &&
               20 * uint64_t(first_backs) >= first_rays;
    }
    Rgb total() const { return direct + indirect; }
    // Of total()'s luminance: the gather's and the direct light's, which are
    // independent.
    double variance() const { return std_error * std_error + direct_std_error * direct_std_error; }
};

// Points marked `inside` whose back hits are mostly on a material that the
// orientation check suspects (`suspect[material]`, orientation.h) are in the
// room, under a surface wound the wrong way (a work plane under an inside-out
// ceiling sees its back over half of its hemisphere): they are readings of
// the design again, and faces_backs() says why they read low.
void attribute_back_faces(std::vector<std::vector<SensorReading>>& readings,
                          const std::vector<char>& suspect);

// One vector per sensor set, in scene order. `emitters`, if given, is the
// same surfaces as geo in fewer patches (a hierarchy's input elements): the
// direct light is taken from its emitting patches, which light a point as
// the many leaves of geo's would, at a fraction of the shadow rays.
std::vector<std::vector<SensorReading>> compute_sensors(
    const SceneGeometry& geo, const std::vector<SensorSet>& sets, const std::vector<Rgb>& radiosity,
    const SensorOptions& opt, size_t* rays = nullptr, const PointLights* luminaires = nullptr,
    const Sky* sky = nullptr, const SceneGeometry* emitters = nullptr);

}  // namespace radsim
