// The radsim program as users and their scripts see it: exit statuses,
// one-line messages, and no half-written output.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "core/image.h"
#include "test_util.h"

using namespace radsim;

namespace {

struct Proc {
    int status;
    std::string out, err;
};

Proc run(const std::string& args, bool no_display = false) {
    std::string errfile = ::testing::TempDir() + "radsim_stderr.txt";
    std::string cmd = std::string(no_display ? "env -u DISPLAY " : "") + RADSIM_BINARY + " " +
                      args + " 2>" + errfile;
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    int st = pclose(p);
    std::ifstream e(errfile);
    std::stringstream ss;
    ss << e.rdbuf();
    return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), out, ss.str()};
}

bool exists(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

TEST(Cli, HelpAndVersion) {
    Proc h = run("--help");
    EXPECT_EQ(h.status, 0);
    EXPECT_NE(h.out.find("solve"), std::string::npos);
    Proc v = run("--version");
    EXPECT_EQ(v.status, 0);
    EXPECT_NE(v.out.find("radsim"), std::string::npos);
}

TEST(Cli, BadCommandLinesExitTwoWithOneLine) {
    for (const char* args :
         {"", "frobnicate", "solve --tolerance abc", "solve --tolerance 2", "solve --solver magic",
          "solve --max-patch-area -1", "solve --memory-limit lots", "render",
          "solve no/such/scene.json", "solve --threads -3", "render --camera nope",
          "bench switches --tolerance -1", "bench switches --tolerance abc"}) {
        Proc r = run(args);
        EXPECT_EQ(r.status, 2) << "radsim " << args << ": " << r.err;
        EXPECT_FALSE(r.err.empty()) << args;
        EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "radsim " << args << ":\n"
                                                                   << r.err;
    }
}

TEST(Cli, BadScenesExitTwoAndWriteNothing) {
    std::ifstream in(test::source_path("tests/data/bad/expected.tsv"));
    std::string line;
    int count = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::string file = line.substr(0, line.find('\t'));
        std::string out = ::testing::TempDir() + "bad_out_" + std::to_string(count++);
        Proc r = run("solve " + test::source_path("tests/data/bad/" + file) + " --out " + out +
                     " --quiet");
        EXPECT_EQ(r.status, 2) << file << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << file << ":\n" << r.err;
        EXPECT_NE(r.err.find(file.substr(0, file.size() - 5)), std::string::npos)
            << "message names no file: " << r.err;
        EXPECT_FALSE(exists(out + "/report.json")) << file;
        EXPECT_FALSE(exists(out + "/sensors.csv")) << file;
    }
    EXPECT_GT(count, 25);
}

TEST(Cli, SolveFurnaceWritesTheSpecFiles) {
    std::string out = ::testing::TempDir() + "furnace_out";
    Proc r =
        run("solve " + test::source_path("data/furnace/scene.json") + " --out " + out + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    std::ifstream rep(out + "/report.json");
    nlohmann::json j = nlohmann::json::parse(rep);
    for (const char* k :
         {"scene", "patches", "solver", "iterations", "residual", "rays", "energy", "timings_s"})
        EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_LT(j["energy"]["balance_rel_error"].get<double>(), 1e-6);
    for (const char* k : {"load", "mesh", "form_factors", "solve", "sensors", "total"})
        EXPECT_TRUE(j["timings_s"].contains(k)) << k;
    // sensors.csv: the header of the spec, and the furnace's exact irradiance of 2 W/m².
    std::ifstream csv(out + "/sensors.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header,
              "set,index,x,y,z,nx,ny,nz,E_r,E_g,E_b,lux,lux_direct,lux_reflected,status,lux_error");
    std::string row;
    int rows = 0;
    while (std::getline(csv, row)) {
        std::vector<std::string> f;
        std::stringstream ss(row);
        for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
        ASSERT_EQ(f.size(), 16u) << row;
        EXPECT_NEAR(std::stod(f[9]), 2.0, 0.01) << row;
        EXPECT_NEAR(std::stod(f[11]), 2.0 * 179, 179 * 0.01) << row;
        // Direct plus reflected is the whole; a point in the furnace is in no solid.
        EXPECT_NEAR(std::stod(f[12]) + std::stod(f[13]), std::stod(f[11]), 1e-6 * std::stod(f[11]));
        EXPECT_EQ(f[14], "ok") << row;
        // The error estimate holds the exact 358 lx, and is no blanket (the
        // furnace's answer is exact but for the solver's residual).
        EXPECT_LE(std::fabs(std::stod(f[11]) - 358), std::stod(f[15])) << row;
        EXPECT_LT(std::stod(f[15]), 1e-4 * 358) << row;
        ++rows;
    }
    EXPECT_TRUE(j.contains("error_estimate"));
    for (auto& set : j["sensors"])
        EXPECT_LT(set["error_estimate"]["bound_rel_max"].get<double>(), 1e-4) << set;
    EXPECT_GT(rows, 0);
    EXPECT_TRUE(exists(out + "/patches.vtp"));
    // report.html: the EN 12464-1 table with every sensor set, and the energy balance.
    std::ifstream html_in(out + "/report.html");
    std::stringstream html;
    html << html_in.rdbuf();
    EXPECT_NE(html.str().find("U<sub>0</sub>"), std::string::npos);
    for (auto& set : j["sensors"]) {
        EXPECT_NE(html.str().find(set["name"].get<std::string>()), std::string::npos);
        // Its error bound, median / worst, as report.json has it.
        char bound[96];
        std::snprintf(bound, sizeof bound, "<td>%.2g%% / %.2g%%</td>",
                      100 * set["error_estimate"]["bound_rel_median"].get<double>(),
                      100 * set["error_estimate"]["bound_rel_max"].get<double>());
        EXPECT_NE(html.str().find(bound), std::string::npos) << bound;
    }
    EXPECT_NE(html.str().find("Energy balance"), std::string::npos);
}

// --mesh hierarchical: the furnace's exact irradiance through the whole
// command (hierarchy, leaves as patches, sensors), the report's hierarchy,
// and what it refuses.
TEST(Cli, SolveHierarchicalFurnace) {
    std::string out = ::testing::TempDir() + "furnace_hier";
    const std::string scene = test::source_path("data/furnace/scene.json");
    Proc r =
        run("solve " + scene + " --mesh hierarchical --tolerance 1e-2 --out " + out + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    std::ifstream rep(out + "/report.json");
    nlohmann::json j = nlohmann::json::parse(rep);
    EXPECT_EQ(j["mesh"], "hierarchical");
    EXPECT_EQ(j["patches"], j["hierarchy"]["leaves"]);
    EXPECT_GT(j["hierarchy"]["links"].get<double>(), 0);
    EXPECT_LT(j["energy"]["balance_rel_error"].get<double>(), 1e-2);
    std::ifstream csv(out + "/sensors.csv");
    std::string row;
    std::getline(csv, row);
    int rows = 0;
    while (std::getline(csv, row)) {
        const double lux = test::csv_lux(row);
        EXPECT_NEAR(lux, 2.0 * 179, 2.0 * 179 * 1e-2) << row;
        ++rows;
    }
    EXPECT_GT(rows, 0);
    for (const char* bad : {" --mesh hierarchical --refine 1", " --mesh hierarchical --matrix-free",
                            " --mesh fine"}) {
        Proc b = run("solve " + scene + bad + " --out " + out + "_bad --quiet");
        EXPECT_EQ(b.status, 2) << bad << ": " << b.err;
        EXPECT_NE(b.err.find("--"), std::string::npos) << b.err;
        EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
        EXPECT_FALSE(exists(out + "_bad/report.json"));
    }
}

// Images that compare across variants: a fixed false-colour range and a
// fixed display key, recorded in the render's JSON; a bad range is refused
// before anything is rendered.
TEST(Cli, RenderWithFixedRangesRecordsThem) {
    const std::string out = ::testing::TempDir() + "render_fixed";
    const std::string scene = test::source_path("data/furnace/scene.json");
    Proc r = run("render " + scene + " --camera main --spp 1 --quiet --method radiosity" +
                 " --luminance-range 10,1000 --exposure-key 100 --out " + out);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(exists(out + "/main_luminance.png")) << "the range implies the map";
    std::ifstream rj(out + "/main_render.json");
    const nlohmann::json j = nlohmann::json::parse(rj);
    EXPECT_EQ(j["false_colour_cd_m2"]["min"].get<double>(), 10);
    EXPECT_EQ(j["false_colour_cd_m2"]["max"].get<double>(), 1000);
    EXPECT_TRUE(j["false_colour_cd_m2"]["fixed"].get<bool>());
    EXPECT_EQ(j["exposure_key_cd_m2"].get<double>(), 100);
    for (const char* bad : {"--luminance-range 0,100", "--luminance-range 500,100",
                            "--luminance-range 5", "--exposure-key -1"}) {
        const std::string dir = out + "_bad";
        Proc b = run("render " + scene + " --camera main --spp 1 --quiet " + bad + " --out " + dir);
        EXPECT_EQ(b.status, 2) << bad << ": " << b.err;
        EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
        EXPECT_FALSE(exists(dir + "/main.png")) << bad;
    }
}

TEST(Cli, RenderEveryMethodWritesLinearAndDisplayImages) {
    // Furnace: every pixel sees radiance B/pi = 2/pi W/(m²·sr) exactly.
    for (const char* method : {"gather", "path", "light", "bdpt", "photon", "radiosity"}) {
        std::string out = ::testing::TempDir() + "render_" + method;
        Proc r = run("render " + test::source_path("data/furnace/scene.json") +
                     " --camera main --spp 4 --quiet --photons 20000 --method " + method +
                     " --false-colour --out " + out);
        ASSERT_EQ(r.status, 0) << method << ": " << r.err;
        EXPECT_TRUE(exists(out + "/main.png")) << method;
        EXPECT_TRUE(exists(out + "/main_luminance.png")) << method;
        std::ifstream rj(out + "/main_render.json");
        nlohmann::json j = nlohmann::json::parse(rj);
        // The furnace's luminance is 179 * 2/pi cd/m² everywhere: the legend's range must hold it.
        EXPECT_LE(j["false_colour_cd_m2"]["min"].get<double>(), 179 * 2 / M_PI * 1.05) << method;
        std::ifstream pfm(out + "/main.pfm", std::ios::binary);
        std::string magic;
        int w = 0, h = 0;
        double scale = 0;
        pfm >> magic >> w >> h >> scale;
        pfm.get();
        ASSERT_EQ(magic, "PF");
        std::vector<float> px(size_t(w) * h * 3);
        pfm.read(reinterpret_cast<char*>(px.data()), std::streamsize(px.size() * 4));
        ASSERT_TRUE(pfm) << method;
        double mean = 0;
        for (float v : px) mean += v;
        mean /= px.size();
        EXPECT_NEAR(mean, 2 / M_PI, 0.02 * 2 / M_PI) << method;
        // The EXR holds the same image.
        const Image exr = read_exr(out + "/main.exr");
        ASSERT_EQ(exr.width, w) << method;
        ASSERT_EQ(exr.height, h) << method;
        double exr_mean = 0;
        for (const Rgb& p : exr.pixels) exr_mean += (p.r + p.g + p.b) / (3.0 * exr.pixels.size());
        EXPECT_NEAR(exr_mean, mean, 1e-6 * mean) << method;
    }
}

// Every render reports its noise estimate; --noise renders passes until it
// is met and records the target; a target outside (0, 1) is refused.
TEST(Cli, RenderReportsItsNoiseAndMeetsATarget) {
    const std::string out = ::testing::TempDir() + "render_noise";
    const std::string scene = test::source_path("data/furnace/scene.json");
    Proc once =
        run("render " + scene + " --camera main --method path --spp 8 --quiet --out " + out);
    ASSERT_EQ(once.status, 0) << once.err;
    std::ifstream j1(out + "/main_render.json");
    const nlohmann::json a = nlohmann::json::parse(j1);
    EXPECT_EQ(a["spp"].get<int>(), 8);
    const double at8 = a["noise"]["estimate"].get<double>();
    EXPECT_GT(at8, 0.0);
    EXPECT_FALSE(a["noise"].contains("target"));
    Proc to = run("render " + scene + " --camera main --method path --spp 8 --noise " +
                  std::to_string(at8 / 2) + " --quiet --out " + out);
    ASSERT_EQ(to.status, 0) << to.err;
    std::ifstream j2(out + "/main_render.json");
    const nlohmann::json b = nlohmann::json::parse(j2);
    EXPECT_TRUE(b["noise"]["met"].get<bool>());
    EXPECT_LE(b["noise"]["estimate"].get<double>(), at8 / 2);
    EXPECT_GE(b["spp"].get<int>(), 32) << "half the noise takes about four times the samples";
    for (const char* bad : {"--noise 1.5", "--noise -0.1"}) {
        Proc r =
            run("render " + scene + " --camera main --quiet " + bad + " --out " + out + "_bad");
        EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
}

// Light and bidirectional paths start at no sky: a daylit scene is refused with
// one line naming the file and the key, and nothing is written.
TEST(Cli, LightPathsRefuseTheSky) {
    const std::string dir = ::testing::TempDir() + "light_sky";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    {
        std::ofstream f(dir + "/scene.json");
        f << R"({"radsim": 1, "name": "daylit",
          "materials": {"grey": {"reflectance": 0.5}},
          "surfaces": [{"polygon": [[0,0,0],[4,0,0],[4,4,0],[0,4,0]], "material": "grey"}],
          "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000},
          "cameras": {"main": {"eye": [2, -3, 2], "target": [2, 2, 0], "width": 32, "height": 24}}})";
    }
    for (const std::string method : {"light", "bdpt", "photon"}) {
        Proc r = run("render " + dir + "/scene.json --camera main --method " + method +
                     " --quiet --out " + dir + "/out");
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_NE(r.err.find("scene.json: sky:"), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(exists(dir + "/out/main.png"));
    }
    Proc p = run("render " + dir +
                 "/scene.json --camera main --method path --spp 1 --quiet --out " + dir + "/out");
    EXPECT_EQ(p.status, 0) << "the same scene renders by path tracing: " << p.err;
}

TEST(Cli, ViewScreenshotOrAClearMessageWithoutDisplay) {
    std::string out = ::testing::TempDir() + "view_out";
    ASSERT_EQ(run("solve " + test::source_path("data/furnace/scene.json") + " --quiet --out " + out)
                  .status,
              0);
    std::string png = out + "/shot.png";
    if (std::getenv("DISPLAY")) {
        Proc r = run("view " + out + "/patches.vtp --screenshot " + png);
        EXPECT_EQ(r.status, 0) << r.err;
        EXPECT_TRUE(exists(png));
        // The screenshot lands in the client report of that directory.
        std::ifstream html_in(out + "/report.html");
        std::stringstream html;
        html << html_in.rdbuf();
        EXPECT_NE(html.str().find("data:image/png;base64,"), std::string::npos);
    }
    Proc r = run("view " + out + "/patches.vtp --screenshot " + png + ".2 </dev/null",
                 /*no_display=*/true);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("xvfb-run"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(png + ".2"));
}

TEST(Cli, ProgressOnATerminalOnly) {
    // util-linux `script` gives the program a terminal; the progress line
    // (stage, percentage, rate, time left) must appear there, and never in a pipe
    // or with --quiet.
    // `script` comes with Debian's essential bsdutils package.
    ASSERT_EQ(std::system("command -v script >/dev/null 2>&1"), 0)
        << "no `script` to provide a terminal";
    std::string out = ::testing::TempDir() + "progress_out",
                log = ::testing::TempDir() + "progress.log";
    // Fresh: with an earlier run's reuse.radsim there would be no form factors
    // to show. Patches of half the bundled area, so that the form factors'
    // stage lasts the second after which the display starts (at the bundled
    // size it took about 1.1 s, and a fast run showed nothing).
    std::filesystem::remove_all(out);
    std::string cmd = "script -qfec \"" + std::string(RADSIM_BINARY) +
                      " solve --max-patch-area 0.00025 --out " + out + "\" " + log +
                      " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string tty = ss.str();
    // The progress line itself (the summary names the stages too).
    const size_t line = tty.find("\033[Kform factors");
    ASSERT_NE(line, std::string::npos) << tty.substr(0, 400);
    const std::string progress = tty.substr(line, tty.find('\r', line + 1) - line);
    EXPECT_NE(progress.find("% "), std::string::npos) << progress;
    EXPECT_NE(progress.find("patches/s"), std::string::npos) << progress;
    EXPECT_NE(progress.find("s left"), std::string::npos) << progress;
    Proc piped =
        run("solve " + test::source_path("data/office/scene.json") + " --out " + out + "_2");
    EXPECT_EQ(piped.err.find("s left"), std::string::npos) << piped.err;
}

// The summary line names what the solver counted: shooting shoots a patch at
// a time (shots), Jacobi sweeps all of them; report.json says the same.
TEST(Cli, SummaryCountsShotsOrSweeps) {
    std::string out = ::testing::TempDir() + "summary_out";
    std::string scene = test::source_path("data/furnace/scene.json");
    for (auto [solver, unit] :
         {std::pair<std::string, std::string>{"", "shots"}, {"jacobi", "sweeps"}}) {
        Proc r = run("solve " + scene + " --out " + out + solver +
                     (solver.empty() ? "" : " --solver " + solver));
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_NE(r.out.find(" " + unit + ", residual"), std::string::npos) << r.out;
        EXPECT_EQ(r.out.find(" iterations, residual"), std::string::npos) << r.out;
        std::ifstream rep(out + solver + "/report.json");
        nlohmann::json j = nlohmann::json::parse(rep);
        EXPECT_EQ(j.value("iterations_unit", std::string()), unit);
    }
}

// The effort chosen from --tolerance (pipeline/effort.h): at 1e-1 radsim casts
// a fraction of the rays and its work-plane illuminance stays within 1% of
// the default's (a tolerance of 1e-2) answer, on a room with interreflection.
TEST(Cli, CoarseToleranceIsCheaperAndWithinIt) {
    std::string dir = ::testing::TempDir() + "radsim_effort";
    std::string scene = test::source_path("data/office/scene.json");
    auto lux_and_rays = [&](const std::string& tol, std::vector<double>& lux) {
        // A fresh directory: an earlier run's reuse.radsim would spare the rays counted here.
        std::filesystem::remove_all(dir + tol);
        Proc p = run("solve " + scene + " --quiet --tolerance " + tol + " --out " + dir + tol);
        EXPECT_EQ(p.status, 0) << p.err;
        std::ifstream f(dir + tol + "/sensors.csv");
        std::string line;
        std::getline(f, line);  // header
        while (std::getline(f, line)) lux.push_back(test::csv_lux(line));
        std::ifstream r(dir + tol + "/report.json");
        nlohmann::json rep = nlohmann::json::parse(r);
        EXPECT_EQ(rep["tolerance"].get<double>(), std::stod(tol));
        return std::make_pair(rep["form_factors"]["rays_per_patch"].get<int>(),
                              rep["rays"].get<double>());
    };
    std::vector<double> coarse, fine;
    auto [rays_coarse, total_coarse] = lux_and_rays("1e-1", coarse);
    auto [rays_fine, total_fine] = lux_and_rays("1e-2", fine);
    EXPECT_EQ(rays_coarse, 64);
    EXPECT_GE(rays_fine, 512);
    EXPECT_LT(total_coarse, 0.2 * total_fine);
    ASSERT_EQ(coarse.size(), fine.size());
    ASSERT_FALSE(fine.empty());
    double num = 0, den = 0;
    for (size_t i = 0; i < fine.size(); ++i) {
        num += (coarse[i] - fine[i]) * (coarse[i] - fine[i]);
        den += fine[i] * fine[i];
    }
    EXPECT_LT(std::sqrt(num / den), 1e-2);
}

// radsim bench: a scene that is not bundled, a scene file that is missing or
// malformed, or a Radiance directory without rtrace, fails at once with one
// line and exit 2, before any table is written.
TEST(Cli, BenchBadScenesAndRadianceExitTwo) {
    std::string dir = ::testing::TempDir() + "radsim_bench_bad";
    const std::string bad = ::testing::TempDir() + "bench_bad_scene.json";
    std::ofstream(bad) << "{\"radsim\": 1, \"surfaces\": [";
    const std::pair<std::string, std::string> cases[] = {
        {"bench switches --scenes furnace,no-such-scene --out " + dir, "no-such-scene"},
        {"bench effort --scenes /no/such/scene.json --out " + dir, "/no/such/scene.json"},
        {"bench effort --scenes " + bad + " --out " + dir, "bench_bad_scene.json"},
        {"bench effort --scenes furnace --radiance /no/such/dir --out " + dir, "/no/such/dir"}};
    for (const auto& [args, named] : cases) {
        Proc p = run(args);
        EXPECT_EQ(p.status, 2) << args << ": " << p.err;
        EXPECT_EQ(std::count(p.err.begin(), p.err.end(), '\n'), 1) << p.err;
        EXPECT_NE(p.err.find(named), std::string::npos) << p.err;
        EXPECT_FALSE(exists(dir + "/switches.csv"));
        EXPECT_FALSE(exists(dir + "/effort.csv"));
    }
}

// The outputs in --out are one run's: a second solve replaces the whole set
// (sensor files of a set the scene no longer has, renders of another run go),
// report.json and each <camera>_render.json name their run, and report.html
// shows only the renders of its own run. A render of the report's run keeps
// its place; a render writes its own images as a set.
TEST(Cli, OutputsInADirectoryAreOneRunsSet) {
    const std::string dir = ::testing::TempDir() + "radsim_one_set";
    std::filesystem::remove_all(dir);
    const std::string a = test::source_path("data/furnace/scene.json");
    // Scene B: the furnace without its "probes" set, and another seed.
    nlohmann::json jb = nlohmann::json::parse(std::ifstream(a));
    jb["sensors"].erase(1);
    jb["settings"]["seed"] = 9;
    const std::string b = ::testing::TempDir() + "radsim_one_set_b.json";
    std::ofstream(b) << jb.dump();
    auto json_of = [&](const std::string& f) {
        return nlohmann::json::parse(std::ifstream(dir + "/" + f));
    };
    auto html = [&] {
        std::ifstream in(dir + "/report.html");
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    auto images = [](const std::string& page) {
        size_t n = 0;
        for (size_t at = page.find("data:image/png"); at != std::string::npos;
             at = page.find("data:image/png", at + 1))
            ++n;
        return n;
    };

    ASSERT_EQ(run("solve " + a + " --quiet --out " + dir).status, 0);
    Proc r = run("render " + a + " --camera main --spp 1 --false-colour --quiet --out " + dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json run_a = json_of("report.json")["run"];
    ASSERT_TRUE(run_a.contains("fingerprint") && run_a.contains("finished")) << run_a;
    EXPECT_EQ(json_of("main_render.json")["run"]["fingerprint"], run_a["fingerprint"]);
    EXPECT_EQ(images(html()), 2u) << "main.png and main_luminance.png of the report's run";
    EXPECT_NE(html().find(run_a["fingerprint"].get<std::string>()), std::string::npos)
        << "the page names its run";

    // The same scene and settings again: the render is of this run and stays.
    ASSERT_EQ(run("solve " + a + " --quiet --out " + dir).status, 0);
    EXPECT_EQ(json_of("report.json")["run"]["fingerprint"], run_a["fingerprint"]);
    EXPECT_TRUE(exists(dir + "/main.png"));
    EXPECT_EQ(images(html()), 2u);

    // A render without --false-colour leaves no false-colour map of the one before.
    ASSERT_EQ(run("render " + a + " --camera main --spp 1 --quiet --out " + dir).status, 0);
    EXPECT_TRUE(exists(dir + "/main.png"));
    EXPECT_FALSE(exists(dir + "/main_luminance.png"));
    EXPECT_EQ(images(html()), 1u);

    // Another run: the old set goes whole.
    ASSERT_EQ(run("solve " + b + " --quiet --out " + dir).status, 0);
    EXPECT_NE(json_of("report.json")["run"]["fingerprint"], run_a["fingerprint"]);
    EXPECT_TRUE(exists(dir + "/sensors_mid-plane.vts"));
    EXPECT_FALSE(exists(dir + "/sensors_probes.vtp")) << "a set scene B does not have";
    for (const char* f : {"main.png", "main.pfm", "main_render.json"})
        EXPECT_FALSE(exists(dir + "/" + f)) << f;
    EXPECT_EQ(images(html()), 0u) << "report.html shows renders of another run";
    for (const auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".radsim-staging"), std::string::npos)
            << e.path();
}

// report.json run.fingerprint names the run: the same scene and settings give
// the same, and each setting that changes the answer another (it followed only
// the mesh, the seed and rays_per_patch: a Jacobi run took the shooting run's
// fingerprint, and report.html kept its renders). A material's colour with its
// channels swapped keeps their sum, which was all the mesh's hash took.
TEST(Cli, RunFingerprintFollowsEverySettingThatChangesTheAnswer) {
    const std::string dir = ::testing::TempDir() + "radsim_fingerprint";
    const std::string a = test::source_path("data/furnace/scene.json");
    nlohmann::json jc = nlohmann::json::parse(std::ifstream(a));
    jc["materials"]["glow"]["reflectance"] = {0.5, 0.2, 0.1};
    const std::string c = ::testing::TempDir() + "radsim_fingerprint_c.json";
    std::ofstream(c) << jc.dump();
    jc["materials"]["glow"]["reflectance"] = {0.2, 0.5, 0.1};
    const std::string d = ::testing::TempDir() + "radsim_fingerprint_d.json";
    std::ofstream(d) << jc.dump();
    auto fingerprint = [&](const std::string& args) {
        std::filesystem::remove_all(dir);
        const Proc p = run("solve " + args + " --quiet --out " + dir);
        EXPECT_EQ(p.status, 0) << args << ": " << p.err;
        return nlohmann::json::parse(std::ifstream(dir + "/report.json"))["run"]["fingerprint"]
            .get<std::string>();
    };
    const std::string base = fingerprint(a);
    EXPECT_EQ(fingerprint(a), base);
    EXPECT_EQ(fingerprint(a + " --threads 1"), base) << "threads do not change the answer";
    std::map<std::string, std::string> seen = {{base, a}};
    for (const std::string& args :
         {a + " --solver jacobi", a + " --solver gauss-seidel", a + " --tolerance 1e-3",
          a + " --sensor-rays 512", a + " --matrix-free", a + " --seed 2",
          a + " --rays-per-patch 300", c, d}) {
        const std::string f = fingerprint(args);
        EXPECT_TRUE(seen.emplace(f, args).second)
            << args << " has the fingerprint " << f << " of " << seen[f];
    }
}

// A closed room whose ceiling is wound the wrong way (facing up, out of the
// room): `solve` warns on stderr with one line naming the ceiling's material,
// and report.json lists it under "orientation"; the furnace (wound right)
// has no warning and an empty list.
TEST(Cli, InsideOutCeilingIsWarnedAbout) {
    const std::string dir = ::testing::TempDir();
    const std::string scene = dir + "inside_out_room.json";
    std::ofstream(scene) << R"({
  "radsim": 1, "name": "inside-out", "units": "m",
  "materials": {
    "wall": { "reflectance": 0.5 },
    "plaster": { "reflectance": 0.7 },
    "lamp": { "reflectance": 0, "emission": { "flux": 100 } }
  },
  "surfaces": [
    { "polygon": [[0,0,0], [4,0,0], [4,4,0], [0,4,0]], "material": "wall" },
    { "polygon": [[0,0,0], [0,0,3], [4,0,3], [4,0,0]], "material": "wall" },
    { "polygon": [[4,0,0], [4,0,3], [4,4,3], [4,4,0]], "material": "wall" },
    { "polygon": [[4,4,0], [4,4,3], [0,4,3], [0,4,0]], "material": "wall" },
    { "polygon": [[0,4,0], [0,4,3], [0,0,3], [0,0,0]], "material": "wall" },
    { "polygon": [[0,0,3], [4,0,3], [4,4,3], [0,4,3]], "material": "plaster" },
    { "polygon": [[1.5,1.5,2.95], [1.5,2.5,2.95], [2.5,2.5,2.95], [2.5,1.5,2.95]], "material": "lamp" }
  ],
  "settings": { "max_patch_area": 0.25, "rays_per_patch": 256 }
})";
    const std::string out = dir + "inside_out_out";
    Proc r = run("solve " + scene + " --out " + out + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("radsim: warning: 100% of the light reaching material 'plaster' lands on "
                         "its back faces"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(out + "/report.json"));
    ASSERT_EQ(j["orientation"]["materials"].size(), 1u) << j["orientation"];
    const nlohmann::json& m = j["orientation"]["materials"][0];
    EXPECT_EQ(m["material"], "plaster");
    EXPECT_DOUBLE_EQ(m["back_share"].get<double>(), 1.0);
    EXPECT_TRUE(m["suspect"].get<bool>());
    EXPECT_NEAR(m["area_m2"].get<double>(), 16.0, 1e-9);

    const std::string furnace_out = dir + "furnace_orientation_out";
    Proc f = run("solve " + test::source_path("data/furnace/scene.json") + " --out " + furnace_out +
                 " --quiet");
    ASSERT_EQ(f.status, 0) << f.err;
    EXPECT_EQ(f.err.find("warning"), std::string::npos) << f.err;
    nlohmann::json fj = nlohmann::json::parse(std::ifstream(furnace_out + "/report.json"));
    EXPECT_TRUE(fj["orientation"]["materials"].empty());
    EXPECT_TRUE(fj["orientation"]["emitters"].empty());
}

// Sensors and cameras that see back faces (issue 16): the inside-out room of
// InsideOutCeilingIsWarnedAbout with a work plane, a point outside the room
// and three cameras. The work plane's points (1.2 m under the ceiling) see
// the ceiling's back over up to two thirds of their hemisphere: they stay
// readings of the room (not "inside": the ceiling is the orientation check's
// suspect) and are warned about by name; the point outside sees only the walls' backs and is
// "inside". A camera in the room sees the ceiling's back, one outside sees the walls' backs, one
// aimed away sees nothing. Wound the right way, the same room warns of none of it and reads more
// light.
TEST(Cli, SensorsAndCamerasThatSeeBackFacesAreWarnedAbout) {
    const std::string dir = ::testing::TempDir() + "back_faces/";
    std::filesystem::create_directories(dir);
    auto write = [&](const std::string& name, const std::string& ceiling) {
        std::ofstream(dir + name) << R"({
  "radsim": 1, "name": "room", "units": "m",
  "materials": {"wall": {"reflectance": 0.5}, "plaster": {"reflectance": 0.7},
                "lamp": {"reflectance": 0, "emission": {"flux": 100}}},
  "surfaces": [
    {"polygon": [[0,0,0], [4,0,0], [4,4,0], [0,4,0]], "material": "wall"},
    {"polygon": [[0,0,0], [0,0,3], [4,0,3], [4,0,0]], "material": "wall"},
    {"polygon": [[4,0,0], [4,0,3], [4,4,3], [4,4,0]], "material": "wall"},
    {"polygon": [[4,4,0], [4,4,3], [0,4,3], [0,4,0]], "material": "wall"},
    {"polygon": [[0,4,0], [0,4,3], [0,0,3], [0,0,0]], "material": "wall"},
    {"polygon": )" + ceiling + R"(, "material": "plaster"},
    {"polygon": [[1.5,1.5,2.95], [1.5,2.5,2.95], [2.5,2.5,2.95], [2.5,1.5,2.95]], "material": "lamp"}
  ],
  "sensors": [
    {"name": "workplane", "grid": {"origin": [0.25,0.25,1.8], "u": [3.5,0,0], "v": [0,3.5,0],
                                   "nu": 7, "nv": 7, "normal": [0,0,1]}},
    {"name": "outside", "points": [[2, -1, 1.0, 0, 1, 0]]}],
  "cameras": {
    "room": {"eye": [3.5,3.5,1.6], "target": [0.5,0.5,1.8], "fov_deg": 60, "width": 64, "height": 48},
    "away": {"eye": [2,-1,1.6], "target": [2,-5,1.6], "fov_deg": 60, "width": 64, "height": 48},
    "outside": {"eye": [2,-3,1.6], "target": [2,2,1.6], "fov_deg": 60, "width": 64, "height": 48}},
  "settings": {"max_patch_area": 0.25, "rays_per_patch": 256}
})";
    };
    write("inside_out.json", "[[0,0,3], [4,0,3], [4,4,3], [0,4,3]]");
    write("right_way.json", "[[0,0,3], [0,4,3], [4,4,3], [4,0,3]]");

    Proc r = run("solve " + dir + "inside_out.json --out " + dir + "io --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("radsim: warning: sensor set 'workplane': 49 of 49 points see the backs "
                         "of one-sided surfaces over a fifth or more of what they see (material "
                         "'plaster')"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("radsim: warning: sensor set 'outside': 1 of 1 points are inside"),
              std::string::npos)
        << r.err;
    nlohmann::json io = nlohmann::json::parse(std::ifstream(dir + "io/report.json"));
    const nlohmann::json& wp = io["sensors"][0];
    EXPECT_EQ(wp["points_inside"], 0);
    EXPECT_EQ(wp["points_facing_backs"], 49);
    ASSERT_EQ(wp["back_materials"].size(), 1u);
    EXPECT_EQ(wp["back_materials"][0]["material"], "plaster");
    EXPECT_EQ(wp["back_materials"][0]["points"], 49);
    EXPECT_EQ(io["sensors"][1]["points_inside"], 1);
    EXPECT_EQ(io["sensors"][1]["points_facing_backs"], 0);

    auto render = [&](const std::string& scene, const std::string& out, const std::string& cam,
                      nlohmann::json& view) {
        Proc p = run("render " + dir + scene + " --camera " + cam + " --out " + dir + out +
                     " --quiet --spp 1");
        EXPECT_EQ(p.status, 0) << p.err;
        view = nlohmann::json::parse(std::ifstream(dir + out + "/" + cam + "_render.json"))["view"];
        return p.err;
    };
    nlohmann::json v;
    std::string err = render("inside_out.json", "io", "room", v);
    EXPECT_NE(err.find("radsim: warning: camera 'room': "), std::string::npos) << err;
    EXPECT_NE(err.find("(material 'plaster' "), std::string::npos) << err;
    EXPECT_GT(v["back_share"].get<double>(), 0.1) << v;
    EXPECT_EQ(v["miss_share"], 0.0) << v;
    ASSERT_EQ(v["back_materials"].size(), 1u) << v;
    EXPECT_EQ(v["back_materials"][0]["material"], "plaster");
    EXPECT_EQ(v["probe_rays"], 64 * 48);

    err = render("inside_out.json", "io", "away", v);
    EXPECT_NE(err.find("radsim: warning: camera 'away' sees no surface"), std::string::npos) << err;
    EXPECT_EQ(v["miss_share"], 1.0) << v;

    err = render("inside_out.json", "io", "outside", v);
    EXPECT_NE(err.find("radsim: warning: camera 'outside': "), std::string::npos) << err;
    EXPECT_NE(err.find("inside a solid or outside the building"), std::string::npos) << err;
    EXPECT_EQ(v["front_share"], 0.0) << v;
    EXPECT_GT(v["back_share"].get<double>(), 0.5) << v;
    EXPECT_EQ(v["back_materials"][0]["material"], "wall");

    // Wound the right way: nothing to warn of in the room, and the work plane
    // gets the ceiling's reflected light.
    Proc ok = run("solve " + dir + "right_way.json --out " + dir + "ok --quiet");
    ASSERT_EQ(ok.status, 0) << ok.err;
    EXPECT_EQ(ok.err.find("workplane"), std::string::npos) << ok.err;
    EXPECT_EQ(ok.err.find("plaster"), std::string::npos) << ok.err;
    nlohmann::json okj = nlohmann::json::parse(std::ifstream(dir + "ok/report.json"));
    EXPECT_EQ(okj["sensors"][0]["points_facing_backs"], 0);
    EXPECT_EQ(okj["sensors"][0]["points_inside"], 0);
    EXPECT_GT(okj["sensors"][0]["lux_avg"].get<double>(), 1.1 * wp["lux_avg"].get<double>());
    err = render("right_way.json", "ok", "room", v);
    EXPECT_EQ(err.find("warning"), std::string::npos) << err;
    EXPECT_EQ(v["back_share"], 0.0) << v;
    EXPECT_EQ(v["front_share"], 1.0) << v;
}

// --fix-orientation (and the scene's "fix_orientation"): a 2 m closed room
// whose ceiling is wound out of it. Without the flag the warning names the
// flag and report.json has no "repaired"; with it one line on stderr names
// what was reversed, report.json lists it, and nothing is suspect any more.
TEST(Cli, FixOrientationReversesTheInsideOutCeiling) {
    const std::string dir = ::testing::TempDir() + "fix_orientation/";
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "room.json") << R"({
  "radsim": 1, "name": "room",
  "materials": {"wall": {"reflectance": 0.5}, "ceiling": {"reflectance": 0.7},
                "lamp": {"emission": {"flux": 100}}},
  "surfaces": [
    {"polygon": [[0,0,0],[2,0,0],[2,2,0],[0,2,0]], "material": "wall"},
    {"polygon": [[0,0,2],[2,0,2],[2,2,2],[0,2,2]], "material": "ceiling"},
    {"polygon": [[0,0,0],[0,0,2],[2,0,2],[2,0,0]], "material": "wall"},
    {"polygon": [[0,2,0],[2,2,0],[2,2,2],[0,2,2]], "material": "wall"},
    {"polygon": [[0,0,0],[0,2,0],[0,2,2],[0,0,2]], "material": "wall"},
    {"polygon": [[2,0,0],[2,0,2],[2,2,2],[2,2,0]], "material": "wall"},
    {"polygon": [[0.75,0.75,1.95],[0.75,1.25,1.95],[1.25,1.25,1.95],[1.25,0.75,1.95]],
     "material": "lamp"}
  ],
  "sensors": [{"name": "desk", "points": [[1, 1, 0.8, 0, 0, 1]]}],
  "settings": {"max_patch_area": 0.1, "tolerance": 0.01}
})";
    Proc plain = run("solve " + dir + "room.json -q --out " + dir + "plain");
    EXPECT_EQ(plain.status, 0) << plain.err;
    EXPECT_NE(plain.err.find("material 'ceiling'"), std::string::npos) << plain.err;
    EXPECT_NE(plain.err.find("--fix-orientation"), std::string::npos) << plain.err;
    nlohmann::json pj = nlohmann::json::parse(std::ifstream(dir + "plain/report.json"));
    EXPECT_FALSE(pj["orientation"].contains("repaired"));
    EXPECT_FALSE(pj["timings_s"].contains("orientation_repair"));

    Proc fixed = run("solve " + dir + "room.json -q --fix-orientation --out " + dir + "fixed");
    EXPECT_EQ(fixed.status, 0) << fixed.err;
    EXPECT_NE(fixed.err.find("fix-orientation: reversed 1 polygon of material 'ceiling' (1 region, "
                             "4 m²)"),
              std::string::npos)
        << fixed.err;
    EXPECT_EQ(std::count(fixed.err.begin(), fixed.err.end(), '\n'), 1) << fixed.err;
    nlohmann::json fj = nlohmann::json::parse(std::ifstream(dir + "fixed/report.json"));
    ASSERT_EQ(fj["orientation"]["repaired"].size(), 1u);
    EXPECT_EQ(fj["orientation"]["repaired"][0]["material"], "ceiling");
    EXPECT_EQ(fj["orientation"]["repaired"][0]["regions"], 1);
    EXPECT_NEAR(fj["orientation"]["repaired"][0]["area_m2"].get<double>(), 4.0, 1e-9);
    EXPECT_TRUE(fj["orientation"]["materials"].empty());
    EXPECT_GT(fj["sensors"][0]["lux_avg"].get<double>(),
              1.05 * pj["sensors"][0]["lux_avg"].get<double>());
}

TEST(Cli, PointsWhoseGatherMissesItsTargetAreReported) {
    // Floor points under a table that see the one lit wall through a slit:
    // most cannot meet the gather's 0.3% at its ray limit. report.json gives
    // each set's worst standard error and the points above the target, and a
    // warning names the set; the furnace's points are exact and say nothing.
    const std::string dir = ::testing::TempDir() + "gather_target/";
    Proc p = run("solve " + test::source_path("tests/data/obstruction/scene.json") + " --out " +
                 dir + " --quiet --threads 2");
    ASSERT_EQ(p.status, 0) << p.err;
    EXPECT_NE(p.err.find("sensor set 'under': at "), std::string::npos) << p.err;
    std::ifstream f(dir + "report.json");
    const auto g = nlohmann::json::parse(f)["sensors"][0]["gather"];
    EXPECT_GT(g["points_over_target"].get<int>(), 0);
    EXPECT_LT(g["points_over_target"].get<int>(), 24);
    EXPECT_GT(g["std_error_rel_max"].get<double>(), g["target_rel"].get<double>());
    EXPECT_EQ(g["max_rays"].get<int>(), 32768);

    const std::string furnace = ::testing::TempDir() + "gather_target_furnace/";
    p = run("solve " + test::source_path("data/furnace/scene.json") + " --out " + furnace +
            " --quiet --threads 2");
    ASSERT_EQ(p.status, 0) << p.err;
    EXPECT_EQ(p.err.find("the gather's standard error"), std::string::npos) << p.err;
    std::ifstream ff(furnace + "report.json");
    const nlohmann::json report = nlohmann::json::parse(ff);
    for (const auto& s : report["sensors"])
        EXPECT_EQ(s["gather"]["points_over_target"].get<int>(), 0) << s["name"];
}

// Daylight through the command line: sensors.csv gains daylight_factor, the
// report its set figures, and the run's fingerprint follows the sky.
// Without the error estimate (--no-error-estimate, or the setting false)
// sensors.csv has the spec's columns alone and report.json no estimate; the
// setting must be a boolean.
TEST(Cli, TheErrorEstimateCanBeLeftOut) {
    const std::string dir = ::testing::TempDir() + "no_error_estimate/";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string furnace = test::source_path("data/furnace/scene.json");
    nlohmann::json scene = nlohmann::json::parse(std::ifstream(furnace));
    scene["settings"]["error_estimate"] = false;
    std::ofstream(dir + "off.json") << scene.dump();
    scene["settings"]["error_estimate"] = 1;
    std::ofstream(dir + "bad.json") << scene.dump();
    for (const std::string& args :
         {"solve " + furnace + " --no-error-estimate --out " + dir + "flag --quiet",
          "solve " + dir + "off.json --out " + dir + "setting --quiet"}) {
        Proc r = run(args);
        ASSERT_EQ(r.status, 0) << args << ": " << r.err;
        const std::string out = args.find("flag") != std::string::npos ? "flag" : "setting";
        std::ifstream csv(dir + out + "/sensors.csv");
        std::string header;
        std::getline(csv, header);
        EXPECT_EQ(header,
                  "set,index,x,y,z,nx,ny,nz,E_r,E_g,E_b,lux,lux_direct,lux_reflected,status");
        nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir + out + "/report.json"));
        EXPECT_FALSE(rep.contains("error_estimate"));
        EXPECT_FALSE(rep["sensors"][0].contains("error_estimate"));
        EXPECT_FALSE(rep["timings_s"].contains("error_estimate"));
    }
    Proc bad = run("solve " + dir + "bad.json --out " + dir + "bad --quiet");
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.err.find("error_estimate"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("bad.json"), std::string::npos) << bad.err;
    EXPECT_FALSE(exists(dir + "bad/report.json"));
}

// Diffusing glazing through the command line: report.json's energy gains
// diffused_W and the summary a glazing line; the render methods that start
// paths at the lights refuse it (exit 2, no output), path renders it.
TEST(Cli, DiffusingGlazingIsReportedAndRefusedWhereNotBuilt) {
    const std::string dir = ::testing::TempDir() + "diffusing_cli/";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "opal.json") << R"({"radsim": 1, "name": "opal",
  "materials": {"grey": {"reflectance": 0.5}, "lamp": {"emission": {"lumens": 3000}},
                "opal": {"reflectance": 0.3, "transmittance": 0.45, "glazing": "diffuse"}},
  "surfaces": [{"box": {"min": [0,0,0], "max": [4,4,3]}, "material": "grey", "faces": "inward"},
               {"polygon": [[0.5,0.5,2.5],[0.5,3.5,2.5],[3.5,3.5,2.5],[3.5,0.5,2.5]],
                "material": "opal"},
               {"polygon": [[1.5,1.5,2.99],[1.5,2.5,2.99],[2.5,2.5,2.99],[2.5,1.5,2.99]],
                "material": "lamp"}],
  "cameras": {"c": {"eye": [0.3, 0.3, 1.5], "target": [3, 3, 1.5], "width": 32, "height": 24}},
  "sensors": [{"name": "p", "points": [[2,2,0.8,0,0,1]]}], "settings": {"max_patch_area": 0.05}})";
    Proc r = run("solve " + dir + "opal.json --out " + dir + "solve --no-error-estimate");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("W sent on through diffusing glazing"), std::string::npos) << r.out;
    nlohmann::json rep = nlohmann::json::parse(std::ifstream(dir + "solve/report.json"));
    EXPECT_GT(rep["energy"]["diffused_W"].get<double>(), 0.0);
    EXPECT_FALSE(rep["energy"].contains("transmitted_W"));  // no clear glass
    EXPECT_LT(rep["energy"]["balance_rel_error"].get<double>(), 1e-6);
    for (const char* method : {"light", "bdpt", "photon"}) {
        Proc bad = run("render " + dir + "opal.json --camera c --method " + method + " --out " +
                       dir + method);
        EXPECT_EQ(bad.status, 2) << method;
        EXPECT_NE(bad.err.find("does not yet carry light through diffusing glazing"),
                  std::string::npos)
            << bad.err;
        EXPECT_FALSE(exists(dir + method + "/c.pfm")) << method;
    }
    Proc path = run("render " + dir + "opal.json --camera c --method path --spp 4 --out " + dir +
                    "path --quiet");
    EXPECT_EQ(path.status, 0) << path.err;
}

TEST(Cli, ASkyAddsTheDaylightFactorAndChangesTheFingerprint) {
    const std::string dir = ::testing::TempDir() + "sky_cli/";
    std::filesystem::create_directories(dir);
    auto write = [&](const std::string& name, const std::string& ground,
                     const std::string& extra = "") {
        std::ofstream(dir + name) << R"({"radsim": 1, "name": "open",)" + extra + R"(
  "materials": {"ground": {"reflectance": 0.2}},
  "surfaces": [{"polygon": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]], "material": "ground"}],
  "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 8000, "ground_reflectance": )" +
                                         ground + R"(},
  "sensors": [{"name": "p", "points": [[5,5,0.5,0,0,1]]}], "settings": {"max_patch_area": 1}})";
    };
    write("a.json", "0.2");
    write("b.json", "0.3");
    Proc a = run("solve " + dir + "a.json --out " + dir + "a --quiet");
    Proc b = run("solve " + dir + "b.json --out " + dir + "b --quiet");
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    EXPECT_EQ(a.err, "");  // a sky is light: no "no surface emits light" warning
    std::ifstream csv(dir + "a/sensors.csv");
    std::string header, row;
    std::getline(csv, header);
    std::getline(csv, row);
    EXPECT_EQ(header,
              "set,index,x,y,z,nx,ny,nz,E_r,E_g,E_b,lux,lux_direct,lux_reflected,status,"
              "daylight_factor,sky_component,lux_error");
    // A row's fields by the header's names.
    auto field = [](const std::string& head, const std::string& line, const std::string& name) {
        std::vector<std::string> h, f;
        std::stringstream hs(head), ls(line);
        for (std::string x; std::getline(hs, x, ',');) h.push_back(x);
        for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
        if (line.back() == ',') f.push_back("");
        const size_t i = size_t(std::find(h.begin(), h.end(), name) - h.begin());
        return i < f.size() ? f[i] : std::string("?");
    };
    const double df = std::stod(field(header, row, "daylight_factor"));
    EXPECT_NEAR(df, 100 * test::csv_lux(row) / 8000, 1e-6);
    EXPECT_NEAR(df, 100, 0.5);
    // Facing up over the open floor the point sees the whole sky and nothing
    // else: its sky component is its daylight factor.
    const double sc = std::stod(field(header, row, "sky_component"));
    EXPECT_NEAR(sc, df, 0.5);
    nlohmann::json ja = nlohmann::json::parse(std::ifstream(dir + "a/report.json"));
    nlohmann::json jb = nlohmann::json::parse(std::ifstream(dir + "b/report.json"));
    EXPECT_NEAR(ja["sensors"][0]["daylight_factor_avg"].get<double>(), df, 1e-6);
    EXPECT_NEAR(ja["sensors"][0]["sky_component_avg"].get<double>(), sc, 1e-6);
    EXPECT_NE(ja["run"]["fingerprint"], jb["run"]["fingerprint"]);
    // The sky's light lands on the floor's top (E_h) and, from the ground
    // beyond the model, on its underside (rho_g E_h): 100 m² x 1.2 x 8000 / 179 W.
    const nlohmann::json& shot = ja["sky"]["first_shot"];
    EXPECT_NEAR(shot["landed_W"].get<double>(), 100 * 1.2 * 8000 / 179.0, 0.005 * 536.3);
    EXPECT_NEAR(shot["landed_W"].get<double>(),
                shot["front_W"].get<double>() + shot["back_W"].get<double>(), 1e-9);
    EXPECT_EQ(ja["sky"]["daylight_factor"], true);
    EXPECT_EQ(ja["sky"]["brightness"], "given");

    // A sky given by its date and time reports its modelled brightness.
    std::ofstream(dir + "d.json") << R"({"radsim": 1, "name": "open",
  "materials": {"ground": {"reflectance": 0.2}},
  "surfaces": [{"polygon": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]], "material": "ground"}],
  "site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
  "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "10:00", "turbidity": 3},
  "sensors": [{"name": "p", "points": [[5,5,0.5,0,0,1]]}], "settings": {"max_patch_area": 1}})";
    Proc d = run("solve " + dir + "d.json --out " + dir + "d");
    ASSERT_EQ(d.status, 0) << d.err;
    EXPECT_NE(d.out.find("lx horizontal (from the date and time)"), std::string::npos) << d.out;
    nlohmann::json jd = nlohmann::json::parse(std::ifstream(dir + "d/report.json"));
    EXPECT_EQ(jd["sky"]["brightness"], "date_time");
    EXPECT_EQ(jd["sky"]["turbidity"], 3.0);
    EXPECT_GT(jd["sky"]["diffuse_horizontal_lux"].get<double>(), 5000);
    EXPECT_GT(jd["sky"]["direct_normal_lux"].get<double>(), 50000);

    // With a lamp as well, the daylight factor (of the sky alone) is left
    // empty, and the luminaires' first shot is theirs alone.
    write("c.json", "0.2", R"(
  "luminaires": [{"point": {"lumens": 1790}, "position": [5, 5, 3]}],)");
    Proc c = run("solve " + dir + "c.json --out " + dir + "c --quiet");
    ASSERT_EQ(c.status, 0) << c.err;
    std::ifstream ccsv(dir + "c/sensors.csv");
    std::getline(ccsv, header);
    std::getline(ccsv, row);
    EXPECT_EQ(field(header, row, "daylight_factor"), "") << row;
    // The sky component is the sky's alone, lamp or not.
    EXPECT_NEAR(std::stod(field(header, row, "sky_component")), sc, 0.5) << row;
    nlohmann::json jc = nlohmann::json::parse(std::ifstream(dir + "c/report.json"));
    EXPECT_EQ(jc["sky"]["daylight_factor"], false);
    EXPECT_FALSE(jc["sensors"][0].contains("daylight_factor_avg"));
    EXPECT_NEAR(jc["luminaires"]["first_shot"]["emitted_W"].get<double>(), 10.0, 1e-9);
    EXPECT_NEAR(jc["sky"]["first_shot"]["landed_W"].get<double>(), shot["landed_W"].get<double>(),
                1e-9);
}
