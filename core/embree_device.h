// The one Embree device of the process (created on first use, with an error
// callback): shared by the ray tracer and the box tree. Core-internal.
#pragma once
#include <embree3/rtcore.h>

namespace radsim {

RTCDevice embree_device();

}  // namespace radsim
