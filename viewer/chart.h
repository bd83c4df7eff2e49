// Log-log charts of error against time for `radsim bench`, drawn with VTK's
// charts (vtkChartXY) offscreen into a PNG.
#pragma once
#include <string>
#include <vector>

namespace radsim {

struct ChartSeries {
    std::string name;           // legend entry
    std::vector<double> x, y;   // points in order of effort; non-positive values are left out
    bool markers_only = false;  // points without a connecting line (runs that are not a sequence)
};

struct ChartSpec {
    std::string title, x_label, y_label;
    std::vector<ChartSeries> series;
    int width = 900, height = 600;
};

// Writes the chart as PNG with logarithmic axes. Returns "" on success, else
// why nothing was written (no display: run under `xvfb-run -a`).
std::string write_loglog_chart(const std::string& png_path, const ChartSpec& spec);

}  // namespace radsim
