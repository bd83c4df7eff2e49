// `radsim view FILE.vtp`: false-colour display of a patches.vtp, interactive
// or as an offscreen screenshot (interface.md, "The command line").
// VTK stays inside viewer.cpp; this header needs nothing but the standard library.
#pragma once
#include <string>
#include <vector>

namespace radsim {

struct ViewOptions {
    std::string file;           // the .vtp to show
    std::string array = "lux";  // cell array to colour by
    std::string screenshot;     // if set: render offscreen to this PNG and return
    int width = 1200, height = 900;
    bool log_scale = false;  // logarithmic colour scale
    // --range MIN,MAX: the colour scale's ends; empty: automatic
    // (automatic_colour_range in colour_range.h, over the patches' area).
    std::vector<double> range;
    bool edges = false;  // draw the patch edges
    // Draw back faces in kBackFaceColour instead of culling them (the default
    // cut-away): a surface wound the wrong way then shows in it.
    bool backfaces = false;
    // Isolux lines: contours of the array (of a sensor grid's points, or the
    // patches' values at their vertices), labelled.
    bool isolux = false;
    // A camera of a scene file to look through (screenshots that match renders).
    std::string scene, camera;
    // The model's up axis for the default view: "z" (radsim's scenes) or "y".
    std::string up = "z";
};

// Back faces under ViewOptions::backfaces: magenta, a colour the turbo colour
// scale never takes.
constexpr double kBackFaceColour[3] = {1.0, 0.0, 1.0};

// Returns the process exit status: 0 success; 2 the file, the array or the
// display is unusable (one line on stderr says which and what to do); 1 any
// other failure, such as an unwritable screenshot. Never aborts for want of an
// X display: it checks for one before creating a render window.
int run_view(const ViewOptions& opt);

}  // namespace radsim
