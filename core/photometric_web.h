// A luminaire's luminous intensity distribution as photometric files give
// it (IES LM-63, EULUMDAT): candela on a web of two angles, with the
// file's symmetry, evaluated in the luminaire's own frame.
//
// The luminaire frame: +x is the C0 plane (the luminaire's length), +y the
// C90 plane, +z up; the photometric nadir is -z (a scene's `aim`).
// Directions of the three photometric types (ANSI/IESNA LM-63-2002, 3.0):
//   type C: gamma from nadir (-z), C counter-clockwise seen from above, from +x:
//           d = (sin g cos C, sin g sin C, -cos g)
//   type B: planes through the horizontal axis +y; photometric zero (H 0, V 0) at
//           nadir, V towards +y:  d = (sin H cos V, sin V, -cos H cos V)
//   type A: planes through the vertical axis; (H 0, V 0) along +x, V the
//           elevation, H clockwise seen from above:  d = (cos V cos H, -cos V sin H, sin V)
#pragma once
#include <string>
#include <vector>

#include "core/vec.h"

namespace radsim {

enum class PhotometricType { C = 1, B = 2, A = 3 };  // LM-63's numbering

struct PhotometricWeb {
    PhotometricType type = PhotometricType::C;
    // The angles as the file lists them, in degrees, strictly ascending:
    // `vertical` (gamma for type C, V for A and B) and `horizontal` (C, or H).
    // Type C: vertical within [0, 180], horizontal either {0} (rotationally
    // symmetric) or from 0 to 90 (quadrant symmetry), 180 (symmetric about the
    // C0-C180 plane) or to past 180 up to 360 (no symmetry; between the last
    // plane and 360 it runs linearly back to C0, as LM-63-1995 allowed), or
    // from 90 to 270 (symmetric about C90-C270).
    // Types A, B: both within [-90, 90]; a range starting at 0 is mirrored.
    std::vector<double> vertical, horizontal;
    // Candela, absolute (every multiplier of the file applied), one row of
    // vertical.size() values per horizontal angle.
    std::vector<double> candela;
    // Rated lumens of the lamps, for relative photometry; 0 when the file
    // is absolute (IES -1).
    double lamp_lumens = 0;
    // The luminous opening, metres: width along y, length along x, height
    // along z; `round`: the width and length are diameters (IES: negative).
    double width = 0, length = 0, height = 0;
    bool round = false;
    // IES tilt data (TILT=INCLUDE or a tilt file): the output's multiplying
    // factors at the lamp's tilt angles (degrees) and the lamp-to-luminaire
    // geometry (1 vertical base-up or -down, 2 horizontal along C0, 3 along
    // C90); empty for TILT=NONE and for EULUMDAT.
    int tilt_geometry = 0;
    std::vector<double> tilt_angles, tilt_factors;
    std::string source;  // the file, for messages

    // Fills in the pole values (mean over the planes, so that the
    // distribution is single-valued there) and checks the web; throws
    // InputError naming `source` when it is not a valid web.
    void finish();
    // Intensity in candela towards the unit direction `d` of the luminaire
    // frame: bilinear in the two angles on the web, mirrored by the file's
    // symmetry, continuous across planes and poles; 0 outside the measured range.
    double intensity(const Vec3& d) const;
    // Intensity at the file's own angles (degrees; any C or H, mirrored).
    double intensity_at(double horizontal_deg, double vertical_deg) const;
    // Luminous flux, lm: the exact integral of the bilinear interpolant over
    // the sphere (sin g dg dC for type C, cos V dV dH for A and B).
    double flux() const;
};

}  // namespace radsim
