#include "core/solar_position.h"

#include <libnova/julian_day.h>
#include <libnova/solar.h>
#include <libnova/transform.h>

#include <cmath>

namespace radsim {

SunPosition solar_position(const Site& site, const LocalTime& t) {
    ln_date date{t.year, t.month, t.day, t.hour, t.minute, t.second};
    // Local time to UTC: the Julian day of the local clock less the zone.
    const double jd = ln_get_julian_day(&date) - site.timezone / 24.0;
    ln_equ_posn equ{};
    ln_get_solar_equ_coords(jd, &equ);
    ln_lnlat_posn observer{site.longitude, site.latitude};
    ln_hrz_posn hrz{};
    ln_get_hrz_from_equ(&equ, &observer, jd, &hrz);
    SunPosition s;
    s.altitude_deg = hrz.alt;
    // libnova counts azimuth from south through west.
    s.azimuth_deg = std::fmod(hrz.az + 180.0, 360.0);
    return s;
}

}  // namespace radsim
