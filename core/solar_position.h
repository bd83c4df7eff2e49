// The sun's position in the sky for a site, a date and a local time, by
// libnova (Meeus, "Astronomical Algorithms": the apparent solar coordinates,
// then the horizontal ones): altitude above the horizon and azimuth from
// north through east, in degrees. Debian's libnova-dev.
#pragma once

namespace radsim {

struct Site {
    double latitude = 0, longitude = 0;  // degrees, north and east positive
    double timezone = 0;                 // hours ahead of UTC of the local time given
    double north_deg = 0;                // the scene's +y turned this far clockwise is north
};

struct LocalTime {
    int year = 2000, month = 1, day = 1, hour = 12, minute = 0;
    double second = 0;
};

struct SunPosition {
    double altitude_deg = 0, azimuth_deg = 0;  // azimuth: 0 north, 90 east
};

SunPosition solar_position(const Site& site, const LocalTime& t);

}  // namespace radsim
