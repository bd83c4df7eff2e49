// Unattended batch runs: determinism, interruption, limits, and numerical
// stress with exact answers.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/output_file.h"
#include "daylight_rooms.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "solvers/sensors/sensors.h"
#include "test_util.h"

using namespace radsim;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int run_quiet(const std::string& args) {
    std::string cmd = std::string(RADSIM_BINARY) + " " + args + " >/dev/null 2>&1";
    int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

bool dir_is_empty_of_outputs(const std::string& dir) {
    for (const char* f : {"sensors.csv", "patches.vtp", "report.json", "report.html"}) {
        struct stat st;
        if (::stat((dir + "/" + f).c_str(), &st) == 0) return false;
    }
    return true;
}

}  // namespace

TEST(Determinism, SameSeedSameBytesForAnyThreadCount) {
    std::string scene = test::source_path("data/office/scene.json");
    std::string a = ::testing::TempDir() + "det_a", b = ::testing::TempDir() + "det_b",
                c = ::testing::TempDir() + "det_c";
    ASSERT_EQ(run_quiet("solve " + scene + " --quiet --threads 2 --seed 5 --out " + a), 0);
    ASSERT_EQ(run_quiet("solve " + scene + " --quiet --threads 2 --seed 5 --out " + b), 0);
    ASSERT_EQ(run_quiet("solve " + scene + " --quiet --threads 1 --seed 5 --out " + c), 0);
    for (const char* f : {"sensors.csv", "patches.vtp"}) {
        std::string x = slurp(a + "/" + f);
        ASSERT_FALSE(x.empty()) << f;
        EXPECT_TRUE(x == slurp(b + "/" + f)) << f << " differs between two identical runs";
        EXPECT_TRUE(x == slurp(c + "/" + f)) << f << " differs between 1 and 2 threads";
    }
    // A different seed changes the Monte Carlo estimates, within their noise.
    std::string d = ::testing::TempDir() + "det_d";
    ASSERT_EQ(run_quiet("solve " + scene + " --quiet --seed 6 --out " + d), 0);
    EXPECT_NE(slurp(a + "/sensors.csv"), slurp(d + "/sensors.csv"));
}

// A run killed outright (SIGKILL) leaves its staging directory
// `.radsim-staging-<pid>/` in --out. The next run removes those whose process
// is gone, says so in one line, and touches nothing else: not a live
// process's (this test's own), not a name that only looks like one, not a
// symbolic link of that name nor what it points to, not a file.
TEST(KilledRun, StagingDirectoriesOfDeadProcessesAreRemovedAndNothingElse) {
    namespace fs = std::filesystem;
    const std::string dir = ::testing::TempDir() + "killed_run";
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto dead_pid = [] {  // a child that has exited and been reaped
        const pid_t pid = fork();
        if (pid == 0) ::_exit(0);
        int status = 0;
        ::waitpid(pid, &status, 0);
        return std::to_string(pid);
    };
    const std::string dead = dead_pid(), dead2 = dead_pid(), dead3 = dead_pid(),
                      own = std::to_string(::getpid());
    const std::string prefix = dir + "/.radsim-staging-";
    fs::create_directories(prefix + dead + "/sub");
    std::ofstream(prefix + dead + "/sensors.csv") << "half a file";
    fs::create_directories(prefix + own);                     // live: kept
    fs::create_directories(prefix + dead + "x");              // not the pattern
    fs::create_directories(prefix + "0" + dead);              // not how a pid is written
    fs::create_directories(dir + "/radsim-staging-" + dead);  // no dot
    fs::create_directories(dir + "/target");
    std::ofstream(dir + "/target/keep.txt") << "keep";
    fs::create_directory_symlink(dir + "/target", prefix + dead2);  // a link: kept
    std::ofstream(prefix + dead3) << "a file";                      // a file: kept
    std::ofstream(dir + "/report.json") << "{}";

    const std::vector<std::string> removed = remove_dead_staging(dir);
    ASSERT_EQ(removed.size(), 1u);
    EXPECT_EQ(removed[0], ".radsim-staging-" + dead);
    EXPECT_FALSE(fs::exists(prefix + dead));
    for (const std::string& kept :
         {prefix + own, prefix + dead + "x", prefix + "0" + dead, dir + "/radsim-staging-" + dead,
          dir + "/target/keep.txt", prefix + dead3, dir + "/report.json"})
        EXPECT_TRUE(fs::exists(kept)) << kept;
    EXPECT_TRUE(fs::is_symlink(prefix + dead2));

    // A solve into the directory does the same and says so in one line on stderr.
    fs::create_directories(prefix + dead);
    const std::string err = ::testing::TempDir() + "killed_run_stderr.txt";
    const std::string cmd = std::string(RADSIM_BINARY) + " solve " +
                            test::source_path("data/furnace/scene.json") + " --quiet --out " + dir +
                            " 2>" + err;
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string said = slurp(err);
    EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
    EXPECT_NE(said.find(".radsim-staging-" + dead), std::string::npos) << said;
    EXPECT_FALSE(fs::exists(prefix + dead));
    EXPECT_TRUE(fs::exists(prefix + own));
    EXPECT_TRUE(fs::exists(dir + "/target/keep.txt"));
    EXPECT_TRUE(fs::exists(dir + "/sensors.csv"));
    fs::remove_all(dir);
}

class Interrupt : public ::testing::TestWithParam<int> {};

TEST_P(Interrupt, StopsWithinASecondAndWritesNothing) {
    const int sig = GetParam();
    std::string out = ::testing::TempDir() + "interrupt_" + std::to_string(sig);
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
        std::string scene = test::source_path("data/fzk-haus/scene.json");
        ::execl(RADSIM_BINARY, RADSIM_BINARY, "solve", scene.c_str(), "--quiet", "--out",
                out.c_str(), (char*)nullptr);
        ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(sig == SIGINT ? 2500 : 6000));
    auto t0 = std::chrono::steady_clock::now();
    ::kill(pid, sig);
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
        ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5))
            << "no exit 5 s after the signal";
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(waited, 1.0) << "took " << waited << " s to stop";
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_TRUE(dir_is_empty_of_outputs(out));
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupt, ::testing::Values(SIGINT, SIGTERM));

// The studies stop on Ctrl-C too, wherever they are. Two seconds in, `bench
// direct` on the Cornell box is in its brute-force comparison (on the FZK-Haus
// it would still be in the form factors, which poll), the loop to prove.
TEST(BenchInterrupt, DirectStopsOnSigint) {
    std::string out = ::testing::TempDir() + "interrupt_bench_direct";
    pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
        ::execl(RADSIM_BINARY, RADSIM_BINARY, "bench", "direct", "--scenes", "cornell-box", "--out",
                out.c_str(), (char*)nullptr);
        ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0)
        << "the bench ended before the signal, status " << status;
    auto t0 = std::chrono::steady_clock::now();
    ::kill(pid, SIGINT);
    while (::waitpid(pid, &status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(5)) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            FAIL() << "no exit 5 s after SIGINT";
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(waited, 3.0) << "took " << waited << " s to stop";
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);
}

namespace {

// Every entry of `dir` with its bytes ("<dir>" for a directory).
std::map<std::string, std::string> entries(const std::string& dir) {
    std::map<std::string, std::string> m;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        m[e.path().filename().string()] = e.is_directory() ? "<dir>" : slurp(e.path().string());
    return m;
}

std::string names(const std::map<std::string, std::string>& m) {
    std::string s;
    for (auto& [k, v] : m) s += " " + k + " (" + std::to_string(v.size()) + " B)";
    return s;
}

}  // namespace

// A full disk while writing the outputs: exit 1 with one line that says so and
// names the file, and the directory keeps the earlier run's complete set, with
// nothing of the new run beside it (interface.md, "Failure").
TEST(DiskFull, ExitOneNamesTheFileAndKeepsTheEarlierSet) {
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a 2 MiB tmpfs needs root";
    const std::string disk = ::testing::TempDir() + "radsim_full_disk";
    ::mkdir(disk.c_str(), 0777);
    if (std::system(("mount -t tmpfs -o size=2m tmpfs " + disk + " 2>/dev/null").c_str()) != 0)
        GTEST_SKIP() << "cannot mount a tmpfs on " << disk
                     << " (a container without CAP_SYS_ADMIN?)";
    struct Unmount {
        std::string at;
        ~Unmount() { (void)std::system(("umount " + at).c_str()); }
    } unmount{disk};
    const std::string out = disk + "/o";
    // The furnace's outputs (1.4 MB, 1.3 MB of it reuse.radsim) fit; the
    // office's (31 MB, its reuse.radsim 30 MB) do not, beside them.
    ASSERT_EQ(run_quiet("solve " + test::source_path("data/furnace/scene.json") +
                        " --quiet --out " + out),
              0);
    const auto before = entries(out);
    const std::string err = ::testing::TempDir() + "full_disk.err";
    const std::string cmd = std::string(RADSIM_BINARY) + " solve " +
                            test::source_path("data/office/scene.json") + " --quiet --out " + out +
                            " 2>" + err;
    const int st = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << WTERMSIG(st);
    EXPECT_EQ(WEXITSTATUS(st), 1);
    const std::string msg = slurp(err);
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
    EXPECT_NE(msg.find("no space left on device"), std::string::npos) << msg;
    // It names the file of the set that did not fit.
    const size_t at = msg.find(out + "/");
    ASSERT_NE(at, std::string::npos) << msg;
    const std::string file =
        msg.substr(at + out.size() + 1, msg.find(':', at) - at - out.size() - 1);
    EXPECT_TRUE(file == "sensors.csv" || file == "patches.vtp" || file == "solution.radsim" ||
                file == "reuse.radsim" || file.rfind("sensors_", 0) == 0)
        << file << " in: " << msg;
    const auto after = entries(out);
    EXPECT_TRUE(after == before) << "before:" << names(before) << "\nafter: " << names(after);
}

TEST(Limits, MemoryLimitIsExitThreeAndSaysWhatToChange) {
    std::string out = ::testing::TempDir() + "memlimit";
    std::string err = ::testing::TempDir() + "memlimit.err";
    // 1 MB cannot even hold the Cornell box's 5,863 patches.
    std::string cmd =
        std::string(RADSIM_BINARY) + " solve --quiet --memory-limit 1M --out " + out + " 2>" + err;
    int st = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 3);
    std::string msg = slurp(err);
    EXPECT_NE(msg.find("--max-patch-area"), std::string::npos) << msg;
    EXPECT_TRUE(dir_is_empty_of_outputs(out));
}

namespace {

struct Box {
    PatchMesh mesh;
    std::unique_ptr<SceneGeometry> geo;
    FormFactors ff;
};

Box furnace(double size, double rho, double patch_fraction) {
    Box b;
    Scene s;
    int m = test::grey(s, "wall", rho, 1.0);
    s.add_box({0, 0, 0}, {size, 0.8 * size, 0.6 * size}, m, true, "box");
    MeshingOptions mo;
    mo.max_patch_area = patch_fraction * size * size;
    b.mesh = mesh_scene(s, mo);
    b.geo = std::make_unique<SceneGeometry>(b.mesh);
    FormFactorOptions fo;
    fo.rays_per_patch = 256;
    b.ff = compute_form_factors(*b.geo, fo);
    return b;
}

}  // namespace

TEST(Stress, NearlyWhiteFurnaceReachesTheAnswerOrSaysSo) {
    // rho = 0.999: 1/(1 - rho) = 1000 bounces deep. Each solver either reaches
    // B = E/(1 - rho) within 0.5% or reports that it did not converge.
    Box b = furnace(1.0, 0.999, 0.05);
    for (const char* method : {"jacobi", "gauss-seidel", "shooting", "bicgstab"}) {
        SolveOptions so;
        so.method = test::solver(method);
        so.tolerance = 1e-7;
        so.max_iterations = 60000;
        RadiositySolution sol = solve_radiosity(b.mesh, b.ff, so);
        double worst = 0;
        for (auto& B : sol.radiosity) worst = std::max(worst, std::fabs(B.g - 1000) / 1000);
        if (sol.converged) {
            EXPECT_LT(worst, 0.005) << method << " claimed convergence";
        } else {
            EXPECT_GT(sol.residual, so.tolerance) << method;
        }
        EXPECT_TRUE(sol.converged) << method << " (not an error of honesty, but of reach)";
    }
}

TEST(Stress, AMillimetreAndTenKilometres) {
    // The same furnace at both ends of the scale gives the same exact answer.
    for (double size : {1e-3, 1e4}) {
        Box b = furnace(size, 0.5, 0.05);
        SolveOptions so;
        so.tolerance = 1e-7;
        RadiositySolution sol = solve_radiosity(b.mesh, b.ff, so);
        ASSERT_TRUE(sol.converged) << size;
        for (auto& B : sol.radiosity) ASSERT_NEAR(B.g, 2.0, 0.01) << "size " << size;
        SensorSet set;
        set.name = "p";
        set.points = {{{0.5 * size, 0.4 * size, 0.3 * size}, {0, 0, 1}}};
        auto r = compute_sensors(*b.geo, {set}, sol.radiosity, SensorOptions{});
        EXPECT_NEAR(r[0][0].total().g, 2.0, 0.01) << "size " << size;
        for (auto& H : sol.irradiance) ASSERT_TRUE(std::isfinite(H.r + H.g + H.b));
    }
}

TEST(Stress, PatchesOfVeryDifferentSizesSideBySide) {
    // A 10 m room whose floor carries a 1 cm² tile: the tiny patch must not
    // disturb the balance, and both read the same irradiance as their neighbours.
    Scene s;
    int w = test::grey(s, "wall", 0.5, 1.0);
    s.add_box({0, 0, 0}, {10, 8, 3}, w, true, "room");
    s.add_polygon(test::rect_z(5, 4, 5.01, 4.01, 1e-4, true, w));
    MeshingOptions mo;
    mo.max_patch_area = 2.0;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactors ff = compute_form_factors(geo, FormFactorOptions{});
    SolveOptions so;
    so.tolerance = 1e-7;
    RadiositySolution sol = solve_radiosity(mesh, ff, so);
    ASSERT_TRUE(sol.converged);
    EnergyBalance eb = energy_balance(mesh, ff, sol.radiosity, sol.irradiance);
    EXPECT_LT(eb.rel_error, 1e-6);
    for (size_t i = 0; i < mesh.size(); ++i) {
        if (mesh.area[i] < 1e-3) {
            EXPECT_NEAR(sol.radiosity[i].g, 2.0, 0.1) << "the tile";
        }
    }
}

TEST(Checkpoint, ResumedSolveEqualsUninterruptedSolve) {
    // A slowly converging closed room (rho = 0.99): stopped by max_iterations
    // (exit 3) with a checkpoint, then resumed with a larger limit, it must
    // give the same bytes as one uninterrupted run.
    std::string dir = ::testing::TempDir();
    for (const char* solver : {"jacobi", "shooting"}) {
        auto scene = [&](int max_iterations) {
            std::string path = dir + "ck_" + solver + std::to_string(max_iterations) + ".json";
            std::ofstream(path) << R"({"radsim": 1, "name": "ck",
                "materials": {"w": {"reflectance": 0.99, "emission": {"exitance": 1}}, "d": {"reflectance": 0.3}},
                "surfaces": [{"box": {"min": [0,0,0], "max": [2,1.5,1]}, "material": "w", "faces": "inward"},
                             {"box": {"min": [0.5,0.5,0], "max": [1,1,0.5]}, "material": "d"}],
                "sensors": [{"name": "p", "points": [[1.5, 0.7, 0.5, 0, 0, 1]]}],
                "settings": {"max_patch_area": 0.1, "rays_per_patch": 256, "solver": ")" +
                                       std::string(solver) +
                                       R"(", "tolerance": 1e-7, "max_iterations": )" +
                                       std::to_string(max_iterations) + "}}";
            return path;
        };
        std::string ck = dir + "ck_" + solver + ".bin";
        std::remove(ck.c_str());
        std::string whole = dir + "ck_whole_" + solver, part = dir + "ck_part_" + solver;
        ASSERT_EQ(run_quiet("solve " + scene(100000) + " --quiet --threads 2 --out " + whole), 0);
        EXPECT_EQ(run_quiet("solve " + scene(20) + " --quiet --threads 2 --checkpoint " + ck +
                            " --out " + part),
                  3)
            << solver << ": the short run should stop at its iteration limit";
        struct stat st;
        ASSERT_EQ(::stat(ck.c_str(), &st), 0) << "no checkpoint written";
        ASSERT_EQ(run_quiet("solve " + scene(100000) + " --quiet --threads 2 --checkpoint " + ck +
                            " --out " + part),
                  0);
        EXPECT_TRUE(slurp(whole + "/patches.vtp") == slurp(part + "/patches.vtp"))
            << solver << ": patches.vtp differs";
        EXPECT_TRUE(slurp(whole + "/sensors.csv") == slurp(part + "/sensors.csv"))
            << solver << ": sensors.csv differs";
        // A checkpoint of other settings is refused, not silently used.
        std::string other = dir + "ck_other.json";
        std::ofstream(other) << slurp(scene(100000))
                                    .replace(slurp(scene(100000)).find("\"rays_per_patch\": 256"),
                                             21, "\"rays_per_patch\": 128");
        EXPECT_EQ(
            run_quiet("solve " + other + " --quiet --checkpoint " + ck + " --out " + part + "_x"),
            2);
    }
}

// The same with the lights that are not patches: a closed room lit by a
// point luminaire and halved by diffusing glazing, and a room lit through a
// clear-glazed window by the overcast sky. A resumed run computes their
// first shot again and takes up the solve where it stopped.
TEST(Checkpoint, ResumedSolveWithLuminairesSkyAndGlazingEqualsUninterruptedSolve) {
    const std::string dir = ::testing::TempDir();
    const std::string lamp = R"("materials": {"w": {"reflectance": 0.95},
                      "pane": {"reflectance": 0.1, "transmittance": 0.6, "glazing": "diffuse"}},
        "surfaces": [{"box": {"min": [0,0,0], "max": [2,1.5,1]}, "material": "w", "faces": "inward"},
                     {"polygon": [[1,0,0],[1,1.5,0],[1,1.5,1],[1,0,1]], "material": "pane"}],
        "luminaires": [{"point": {"lumens": 1000}, "position": [0.5, 0.7, 0.8]}],
        "sensors": [{"name": "p", "points": [[1.5, 0.7, 0.5, 0, 0, 1], [0.5, 0.7, 0.2, 0, 0, 1]]}],)";
    const std::string sky =
        R"("materials": {"grey": {"reflectance": 0.8}, "floor": {"reflectance": 0.8},
                      "glass": {"reflectance": 0.08, "transmittance": 0.88, "glazing": "clear"}},
        "surfaces": [)" +
        std::string(test::kWindowRoom) +
        R"(, {"polygon": [[1,0,0.9],[3,0,0.9],[3,0,2.1],[1,0,2.1]], "material": "glass"}],
        "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000},
        "sensors": [{"name": "p", "points": [[2, 1, 0.8, 0, 0, 1], [2, 3.5, 0.8, 0, 0, 1]]}],)";
    struct Case {
        const char* name;
        const std::string& body;
        const char* solver;
    };
    for (const Case& c : {Case{"lamp", lamp, "shooting"}, Case{"sky", sky, "gauss-seidel"}}) {
        auto scene = [&](int max_iterations) {
            std::string path = dir + "ckl_" + c.name + std::to_string(max_iterations) + ".json";
            std::ofstream(path)
                << R"({"radsim": 1, "name": "ck", )" + c.body +
                       R"( "settings": {"max_patch_area": 0.25, "rays_per_patch": 256, "solver": ")" +
                       c.solver + R"(", "tolerance": 1e-7, "max_iterations": )" +
                       std::to_string(max_iterations) + "}}";
            return path;
        };
        const std::string ck = dir + "ckl_" + c.name + ".bin";
        std::remove(ck.c_str());
        const std::string whole = dir + "ckl_whole_" + c.name, part = dir + "ckl_part_" + c.name;
        ASSERT_EQ(run_quiet("solve " + scene(100000) + " --quiet --threads 2 --out " + whole), 0)
            << c.name;
        EXPECT_EQ(run_quiet("solve " + scene(c.solver == std::string("shooting") ? 20 : 3) +
                            " --quiet --threads 2 --checkpoint " + ck + " --out " + part),
                  3)
            << c.name << ": the short run should stop at its iteration limit";
        struct stat st;
        ASSERT_EQ(::stat(ck.c_str(), &st), 0) << c.name << ": no checkpoint written";
        ASSERT_EQ(run_quiet("solve " + scene(100000) + " --quiet --threads 2 --checkpoint " + ck +
                            " --out " + part),
                  0)
            << c.name;
        EXPECT_TRUE(slurp(whole + "/patches.vtp") == slurp(part + "/patches.vtp"))
            << c.name << ": patches.vtp differs";
        EXPECT_TRUE(slurp(whole + "/sensors.csv") == slurp(part + "/sensors.csv"))
            << c.name << ": sensors.csv differs";
        const nlohmann::json a = nlohmann::json::parse(slurp(whole + "/report.json")),
                             b = nlohmann::json::parse(slurp(part + "/report.json"));
        EXPECT_EQ(a["energy"], b["energy"]) << c.name;
    }
}

TEST(Limits, MatrixThatDoesNotFitIsSolvedWithoutStoringIt) {
    // The office's matrix needs ~0.5 GB; with 40 MB radsim shoots with rows
    // computed on demand instead, and must agree with the stored solution.
    std::string scene = test::source_path("data/office/scene.json");
    std::string a = ::testing::TempDir() + "mf_stored", b = ::testing::TempDir() + "mf_free";
    ASSERT_EQ(run_quiet("solve " + scene + " --quiet --out " + a), 0);
    ASSERT_EQ(run_quiet("solve " + scene + " --quiet --memory-limit 40M --out " + b), 0);
    nlohmann::json rb = nlohmann::json::parse(slurp(b + "/report.json"));
    EXPECT_TRUE(rb["form_factors"]["matrix_free"].get<bool>());
    EXPECT_LT(rb["energy"]["balance_rel_error"].get<double>(), 1e-6);
    auto lux = [](const std::string& csv) {
        std::vector<double> v;
        std::stringstream ss(csv);
        std::string line;
        std::getline(ss, line);
        while (std::getline(ss, line)) v.push_back(test::csv_lux(line));
        return v;
    };
    std::vector<double> x = lux(slurp(a + "/sensors.csv")), y = lux(slurp(b + "/sensors.csv"));
    ASSERT_EQ(x.size(), y.size());
    double sum = 0, diff = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        sum += x[i];
        diff += std::fabs(x[i] - y[i]);
        EXPECT_NEAR(y[i], x[i], 0.03 * x[i] + 0.5) << "sensor " << i;
    }
    EXPECT_LT(diff / sum, 0.01) << "mean relative difference of the sensors";
}

TEST(Meshing, DroppedAreaIsInTheReportAndWarnedOnce) {
    // A floor and, in its plane, a sliver 2^-20 m (0.95 µm) high (below the
    // 34 µm simplification tolerance at 0.05 m² patches; on the snapping
    // grid, 2^-23 m here): left out, and said so.
    const std::string dir = ::testing::TempDir() + "dropped";
    ::mkdir(dir.c_str(), 0755);
    {
        std::ofstream f(dir + "/scene.json");
        f << R"({"radsim": 1, "units": "m",
                 "materials": {"floor": {"reflectance": 0.5}, "lamp": {"reflectance": 0.5, "emission": {"exitance": 10}}},
                 "surfaces": [
                   {"polygon": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "material": "floor"},
                   {"polygon": [[1.5, 0, 0], [1.625, 0, 0], [1.5625, 9.5367431640625e-7, 0]], "material": "floor"},
                   {"polygon": [[0, 0, 1], [0, 1, 1], [1, 1, 1], [1, 0, 1]], "material": "lamp"}]})";
    }
    const std::string cmd = std::string(RADSIM_BINARY) + " solve " + dir +
                            "/scene.json --quiet --out " + dir + "/out 2>" + dir + "/err";
    std::filesystem::remove_all(dir + "/out");
    // Twice into one directory: the second run takes the first's mesh
    // (reuse.radsim) and still says the warning, once.
    for (const char* reused : {"[]", "[\"mesh\",\"form_factors\"]"}) {
        const int st = std::system(cmd.c_str());
        ASSERT_TRUE(WIFEXITED(st));
        ASSERT_EQ(WEXITSTATUS(st), 0);
        const std::string err = slurp(dir + "/err");
        EXPECT_NE(err.find("warning: meshing the region of material 'floor'"), std::string::npos)
            << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        const auto report = nlohmann::json::parse(slurp(dir + "/out/report.json"));
        EXPECT_EQ(report["reused"].dump(), reused);
        EXPECT_NEAR(report["meshing"]["dropped_area_m2"].get<double>(),
                    0.5 * 0.125 * std::ldexp(1.0, -20), 1e-15);
        EXPECT_EQ(report["meshing"]["recovered_regions"].get<int>(), 0);
    }
}
