// Inside-out and back-facing geometry (issue 16): light that lands on the back
// of a one-sided surface is absorbed there and lost to the room. A ceiling
// wound the wrong way takes the room's reflected light on its back; a lamp
// facing into such a ceiling sends its light into it. Both leave the room
// dark without an error, so they are measured from the hemisphere rows' back
// hits (FormFactorStats::back_hits) and the solution:
//   back power on patch j  P_back,j  = sum_i A_i B_i n_ij / R   (n_ij of row i's R rays hit j's
//   back) front power on patch j P_front,j = A_j H_j = sum_i G_ji B_i
// in W, grey-equivalent (the mean of the channels, as EnergyBalance).
#pragma once
#include <vector>

#include "solvers/radiosity/radiosity_solver.h"

namespace radsim {

// Per patch: the power landing on its back and on its front, W.
struct BackLight {
    std::vector<double> back_W, front_W;
};
BackLight back_light(const PatchMesh& mesh, const FormFactorStats& ff, const std::vector<Rgb>& B,
                     const std::vector<Rgb>& H);

// A material whose back faces receive light: back_share = back / (back + front).
// `regions` and `area_m2` count its planar regions whose own back share passes
// kSuspectShare. Emitting materials are left out (the back of a luminaire's
// housing receives light as a matter of course): they are EmitterOrientation's.
struct MaterialOrientation {
    int material = -1;
    double back_W = 0, front_W = 0, back_share = 0, area_m2 = 0;
    int regions = 0;
    bool suspect = false;  // back_share > kSuspectShare and back_W >= kSuspectPower of the emitted
};

// An emitting material whose light lands on backs: back_share = sum A E back / sum A E.
struct EmitterOrientation {
    int material = -1;
    double emitted_W = 0, back_W = 0, back_share = 0;
    bool suspect = false;  // back_share > kSuspectShare
};

struct Orientation {
    double emitted_W = 0;
    std::vector<MaterialOrientation> materials;  // above the floor below, most back power first
    std::vector<EmitterOrientation> emitters;    // above the floor, largest share first
    size_t suspects() const;
};

constexpr double kSuspectShare = 0.2;   // back share of the light received, or sent
constexpr double kSuspectPower = 0.01;  // of the emitted power (materials only)
constexpr double kListShare = 0.01;     // listed (report.json) from this back share ...
constexpr double kListPower = 1e-3;     // ... and this fraction of the emitted power (materials)

// Empty when the factors hold no back hits (matrix-free shooting).
Orientation check_orientation(const PatchMesh& mesh, const FormFactorStats& ff,
                              const RadiositySolution& solution);

}  // namespace radsim
