#include "cli/html_report.h"

#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/output_file.h"

namespace radsim {

namespace {

std::string read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        unsigned v =
            (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
        out += t[v >> 18];
        out += t[(v >> 12) & 63];
        out += t[(v >> 6) & 63];
        out += t[v & 63];
    }
    if (i + 1 == in.size()) {
        unsigned v = (unsigned char)in[i] << 16;
        out += t[v >> 18];
        out += t[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == in.size()) {
        unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
        out += t[v >> 18];
        out += t[(v >> 12) & 63];
        out += t[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

std::string esc(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<')
            o += "&lt;";
        else if (c == '>')
            o += "&gt;";
        else if (c == '&')
            o += "&amp;";
        else if (c == '"')
            o += "&quot;";
        else
            o += c;
    }
    return o;
}

std::string num(double v, int prec = 4) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", prec, v);
    return b;
}

}  // namespace

std::string run_fingerprint_of(const std::string& json_path) {
    std::ifstream in(json_path);
    if (!in) return "";
    try {
        const nlohmann::json j = nlohmann::json::parse(in);
        return j.value("run", nlohmann::json::object()).value("fingerprint", std::string());
    } catch (const nlohmann::json::exception&) {
        return "";
    }
}

void write_html_report(const std::string& dir) {
    std::ifstream probe(dir + "/report.json");
    if (!probe) return;
    nlohmann::json r;
    try {
        r = nlohmann::json::parse(probe);
    } catch (const nlohmann::json::exception&) {
        return;
    }
    write_file_atomic(dir + "/report.html", html_report_page(r, dir));
}

std::string html_report_page(const nlohmann::json& r, const std::string& dir) {
    const nlohmann::json run = r.value("run", nlohmann::json::object());
    const std::string fingerprint = run.value("fingerprint", std::string());
    std::ostringstream h;
    std::string name = r.value("scene", std::string("scene"));
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>radsim — "
      << esc(name)
      << "</title>\n<style>body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem "
         "auto;color:#222}"
         "table{border-collapse:collapse;margin:1rem 0}td,th{border:1px solid #ccc;padding:.3rem "
         ".6rem;text-align:right}"
         "th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}img{max-width:100%;"
         "border:1px solid #ccc}"
         ".ok{color:#2a7}.bad{color:#c33}</style></head><body>\n";
    h << "<h1>Lighting report: " << esc(name) << "</h1>\n";
    h << "<p>" << r.value("patches", 0) << " patches, solver "
      << esc(r.value("solver", std::string())) << ", " << r.value("iterations", 0) << " "
      << esc(r.value("iterations_unit", std::string("iterations"))) << ", residual "
      << num(r.value("residual", 0.0), 3) << " "
      << (r.value("converged", false) ? "<span class=ok>(converged)</span>"
                                      : "<span class=bad>(not converged)</span>")
      << ".</p>\n";
    if (!fingerprint.empty())
        h << "<p>Run " << esc(fingerprint) << ", finished "
          << esc(run.value("finished", std::string())) << ".</p>\n";
    h << "<h2>Work planes and measuring points</h2>\n<p>Illuminance as EN 12464-1 asks of a work "
         "plane: "
         "minimum, average and maximum, and the uniformity U<sub>0</sub> = "
         "E<sub>min</sub>/E<sub>avg</sub>.</p>\n"
         "<table><tr><th>sensor set</th><th>points</th><th>E<sub>min</sub> "
         "(lx)</th><th>E<sub>avg</sub> (lx)</th>"
         "<th>E<sub>max</sub> (lx)</th><th>U<sub>0</sub></th>"
         "<th>error bound, median / worst</th></tr>\n";
    const nlohmann::json sensors = r.value("sensors", nlohmann::json::array());
    for (auto& s : sensors) {
        // The sensors' error estimate (report.json sensors[].error_estimate), when made.
        std::string bound = "&ndash;";
        if (s.contains("error_estimate")) {
            const nlohmann::json& e = s["error_estimate"];
            bound = num(100 * e.value("bound_rel_median", 0.0), 2) + "% / " +
                    num(100 * e.value("bound_rel_max", 0.0), 2) + "%";
        }
        h << "<tr><td>" << esc(s.value("name", std::string())) << "</td><td>"
          << s.value("points", 0) << "</td><td>" << num(s.value("lux_min", 0.0)) << "</td><td>"
          << num(s.value("lux_avg", 0.0)) << "</td><td>" << num(s.value("lux_max", 0.0))
          << "</td><td>" << num(s.value("uniformity_U0", 0.0), 3) << "</td><td>" << bound
          << "</td></tr>\n";
    }
    h << "</table>\n<h2>Surfaces by material</h2>\n<table><tr><th>material</th><th>area (m²)</th>"
         "<th>average illuminance (lx)</th></tr>\n";
    const nlohmann::json materials = r.value("materials", nlohmann::json::object());
    for (auto& [k, v] : materials.items())
        h << "<tr><td>" << esc(k) << "</td><td>" << num(v.value("area_m2", 0.0)) << "</td><td>"
          << num(v.value("lux_avg", 0.0)) << "</td></tr>\n";
    h << "</table>\n";
    auto e = r.value("energy", nlohmann::json::object());
    h << "<h2>Energy balance</h2>\n<table><tr><th>emitted (W)</th><th>absorbed (W)</th><th>escaped "
         "(W)</th>"
         "<th>relative error</th></tr><tr><td>"
      << num(e.value("emitted_W", 0.0), 6) << "</td><td>" << num(e.value("absorbed_W", 0.0), 6)
      << "</td><td>" << num(e.value("escaped_W", 0.0), 6) << "</td><td>"
      << num(e.value("balance_rel_error", 0.0), 2) << "</td></tr></table>\n";
    // Pictures: the renders of this run and the PNGs without a render record,
    // each render with its record's caption.
    std::vector<std::string> pngs;
    if (DIR* d = ::opendir(dir.c_str())) {
        while (dirent* ent = ::readdir(d)) {
            std::string f = ent->d_name;
            if (f.size() > 4 && f.substr(f.size() - 4) == ".png" &&
                f.find(".tmp.") == std::string::npos)
                pngs.push_back(f);
        }
        ::closedir(d);
    }
    std::sort(pngs.begin(), pngs.end());
    bool heading = false;
    for (const std::string& f : pngs) {
        std::string stem = f.substr(0, f.size() - 4);
        std::string record = dir + "/" + stem + "_render.json";
        const std::string lum = "_luminance";
        if (!std::ifstream(record) && stem.size() > lum.size() &&
            stem.compare(stem.size() - lum.size(), lum.size(), lum) == 0)
            record = dir + "/" + stem.substr(0, stem.size() - lum.size()) + "_render.json";
        std::ifstream rj(record);
        if (rj && run_fingerprint_of(record) != fingerprint) continue;  // a render of another run
        if (!heading) h << "<h2>Views</h2>\n";
        heading = true;
        std::string caption = stem;
        if (rj) {
            try {
                nlohmann::json j = nlohmann::json::parse(rj);
                caption += " — " + j.value("method", std::string()) + ", " +
                           std::to_string(j.value("spp", 0)) +
                           " samples per pixel, mean luminance " +
                           num(j.value("mean_luminance_cd_m2", 0.0)) + " cd/m²";
            } catch (const nlohmann::json::exception&) {
            }
        }
        h << "<figure><img alt=\"" << esc(stem) << "\" src=\"data:image/png;base64,"
          << base64(read_all(dir + "/" + f)) << "\"><figcaption>" << esc(caption)
          << "</figcaption></figure>\n";
    }
    const nlohmann::json timings = r.value("timings_s", nlohmann::json::object());
    h << "<p><small>Written by radsim from report.json; timings: total "
      << num(timings.value("total", 0.0), 3) << " s.</small></p>\n</body></html>\n";
    return h.str();
}

}  // namespace radsim
