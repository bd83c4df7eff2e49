// Whether VTK can open a render window here. VTK's X11 window aborts the
// process when there is no display, so every offscreen or onscreen rendering
// asks first.
#pragma once
#include <string>

namespace radsim {

// Empty when an X display with OpenGL (GLX) is reachable, else why not.
std::string x_display_problem();

}  // namespace radsim
