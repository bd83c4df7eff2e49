// A connection to the X display for VTK's render windows. VTK's X11 window
// aborts the process when it cannot connect, so radsim connects first, says
// why not when it cannot, and hands the connection to VTK (SetDisplayId):
// VTK then opens none of its own.
#pragma once
#include <string>

namespace radsim {

class XConnection {
  public:
    // Opens $DISPLAY and checks it has OpenGL (GLX). Xvfb has been seen to
    // refuse about one connection in ten at random (the same loop of
    // XOpenDisplay/XCloseDisplay fails 0 to 19 times in 200), so a refused
    // open is retried for up to two seconds.
    XConnection();
    ~XConnection();
    XConnection(const XConnection&) = delete;
    XConnection& operator=(const XConnection&) = delete;
    void* display() const { return display_; }               // Display*, or null
    const std::string& problem() const { return problem_; }  // empty when connected

  private:
    void* display_ = nullptr;
    std::string problem_;
};

}  // namespace radsim
