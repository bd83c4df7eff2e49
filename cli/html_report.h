// report.html: a self-contained page for the client — the sensor-set table
// (Emin, Eavg, Emax, U0), averages per material, the energy balance, and every
// PNG in the output directory of the report's run (viewer screenshots, rendered
// views) inlined.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace radsim {

// The page for `report` (a report.json): its run, and of the PNGs in DIR the
// renders of that run (a `<camera>_render.json` whose run.fingerprint is the
// report's, for `<camera>.png` and `<camera>_luminance.png`) and the pictures
// that have no render record (viewer screenshots).
std::string html_report_page(const nlohmann::json& report, const std::string& dir);
// Reads DIR/report.json and writes DIR/report.html from it.
// Does nothing when DIR has no report.json.
void write_html_report(const std::string& dir);

// run.fingerprint of a `<camera>_render.json` (or a report.json); empty when
// the file or the key is missing.
std::string run_fingerprint_of(const std::string& json_path);

}  // namespace radsim
