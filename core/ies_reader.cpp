// IES LM-63 into a PhotometricWeb. The layout (ANSI/IESNA LM-63-1995, -2002,
// ANSI/IES LM-63-2019): an optional format line, keyword lines up to
// "TILT=", the tilt block when TILT=INCLUDE, then numbers separated by blanks,
// commas or line ends:
//   lamps, lumens per lamp (-1: absolute photometry), candela multiplier,
//   vertical and horizontal angle counts, photometric type (1 C, 2 B, 3 A),
//   units (1 feet, 2 metres), width, length, height of the luminous opening;
//   ballast factor, a field whose meaning changed (1995: ballast-lamp
//   photometric factor; 2002: "future use", 1; 2019: file generation type),
//   input watts; the vertical angles, the horizontal angles, and the candela
//   values plane by plane (one plane per horizontal angle).
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/photometric_reader.h"

namespace radsim {

namespace {

struct Token {
    std::string text;
    size_t line;
};

// The numbers after the TILT= line, each with the line it stands on.
class Numbers {
  public:
    Numbers(const std::string& path, std::vector<Token> tokens, size_t last_line)
        : path_(path), tokens_(std::move(tokens)), last_line_(last_line) {}

    [[noreturn]] void fail(size_t line, const std::string& what) const {
        throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
    }
    double number(const char* what) {
        if (next_ >= tokens_.size()) fail(last_line_, std::string("the file ends before ") + what);
        const Token& t = tokens_[next_++];
        char* end = nullptr;
        const double x = std::strtod(t.text.c_str(), &end);
        if (end == t.text.c_str() || *end != '\0' || !std::isfinite(x))
            fail(t.line, "'" + t.text + "' is not a number (" + what + ")");
        return x;
    }
    // A whole number in [lo, hi].
    int count(const char* what, int lo, int hi) {
        const size_t line = next_ < tokens_.size() ? tokens_[next_].line : last_line_;
        const double x = number(what);
        if (x != std::floor(x) || x < lo || x > hi)
            fail(line, std::string(what) + " is " + tokens_[next_ - 1].text +
                           ", not a whole number from " + std::to_string(lo) + " to " +
                           std::to_string(hi));
        return int(x);
    }
    size_t line() const { return next_ < tokens_.size() ? tokens_[next_].line : last_line_; }
    bool done() const { return next_ >= tokens_.size(); }

  private:
    std::string path_;
    std::vector<Token> tokens_;
    size_t last_line_, next_ = 0;
};

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::string cur;
    for (char ch : text) {
        if (ch == '\n') {
            if (!cur.empty() && cur.back() == '\r') cur.pop_back();
            lines.push_back(cur);
            cur.clear();
        } else
            cur += ch;
    }
    if (!cur.empty()) lines.push_back(cur);
    return lines;
}

std::vector<Token> tokens_of(const std::vector<std::string>& lines, size_t from) {
    std::vector<Token> out;
    for (size_t i = from; i < lines.size(); ++i) {
        std::string cur;
        for (char ch : lines[i] + " ") {
            if (std::isspace(static_cast<unsigned char>(ch)) || ch == ',') {
                if (!cur.empty()) out.push_back({cur, i + 1});
                cur.clear();
            } else
                cur += ch;
        }
    }
    return out;
}

std::string read_file(const std::string& path, const char* what) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw InputError(path + ": is a directory, not an " + what);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the " + what);
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw InputError(path + ": read error");
    return s.str();
}

// The tilt block: geometry, count, angles, factors.
void read_tilt(Numbers& n, PhotometricWeb& web) {
    web.tilt_geometry = n.count("the lamp-to-luminaire geometry", 1, 3);
    const int count = n.count("the number of tilt angles", 1, 1000);
    for (int i = 0; i < count; ++i) {
        const size_t line = n.line();
        web.tilt_angles.push_back(n.number("a tilt angle"));
        if (i > 0 && !(web.tilt_angles[size_t(i)] > web.tilt_angles[size_t(i) - 1]))
            n.fail(line, "tilt angles are not ascending");
    }
    for (int i = 0; i < count; ++i) {
        const size_t line = n.line();
        const double f = n.number("a tilt multiplying factor");
        if (f < 0) n.fail(line, "a tilt multiplying factor is negative");
        web.tilt_factors.push_back(f);
    }
}

}  // namespace

PhotometricWeb read_ies_text(const std::string& text, const std::string& path) {
    if (text.find('\0') != std::string::npos)
        throw InputError(path + ": not a text file (an IES file is text)");
    const std::vector<std::string> lines = split_lines(text);
    // The format line: LM-63-1986 has none, 1991 says IESNA91.
    int version = 1986;
    if (!lines.empty()) {
        const std::string& first = lines[0];
        if (first.rfind("IESNA:LM-63-1995", 0) == 0)
            version = 1995;
        else if (first.rfind("IESNA:LM-63-2002", 0) == 0)
            version = 2002;
        else if (first.rfind("IES:LM-63-2019", 0) == 0)
            version = 2019;
        else if (first.rfind("IESNA91", 0) == 0)
            version = 1991;
    }
    size_t tilt = 0;
    while (tilt < lines.size()) {
        size_t k = 0;
        while (k < lines[tilt].size() && std::isspace(static_cast<unsigned char>(lines[tilt][k])))
            ++k;
        if (lines[tilt].compare(k, 5, "TILT=") == 0) break;
        ++tilt;
    }
    if (tilt == lines.size())
        throw InputError(path + ": no 'TILT=' line: not an IES LM-63 photometric file");
    std::string tilt_value = lines[tilt].substr(lines[tilt].find("TILT=") + 5);
    while (!tilt_value.empty() && std::isspace(static_cast<unsigned char>(tilt_value.back())))
        tilt_value.pop_back();
    while (!tilt_value.empty() && std::isspace(static_cast<unsigned char>(tilt_value.front())))
        tilt_value.erase(0, 1);

    PhotometricWeb web;
    web.source = path;
    Numbers n(path, tokens_of(lines, tilt + 1), lines.size());
    if (tilt_value == "INCLUDE")
        read_tilt(n, web);
    else if (tilt_value != "NONE") {
        if (tilt_value.empty()) n.fail(tilt + 1, "TILT= names nothing (NONE, INCLUDE or a file)");
        // A tilt file, relative to the IES file: the same block on its own.
        const size_t slash = path.find_last_of('/');
        const std::string tilt_path = tilt_value[0] == '/' || slash == std::string::npos
                                          ? tilt_value
                                          : path.substr(0, slash + 1) + tilt_value;
        // Its faults are named in the IES file's terms first: the line that names it.
        try {
            const std::vector<std::string> tl = split_lines(read_file(tilt_path, "IES tilt file"));
            Numbers tn(tilt_path, tokens_of(tl, 0), tl.size());
            read_tilt(tn, web);
        } catch (const InputError& e) {
            n.fail(tilt + 1, "TILT=" + tilt_value + ": " + e.what());
        }
    }
    const int lamps = n.count("the number of lamps", 1, 1000);
    const size_t lumens_line = n.line();
    const double lumens = n.number("the lumens per lamp");
    if (!(lumens > 0) && lumens != -1)
        n.fail(lumens_line, "the lumens per lamp must be positive, or -1 for absolute photometry");
    const size_t mult_line = n.line();
    const double multiplier = n.number("the candela multiplier");
    if (!(multiplier > 0)) n.fail(mult_line, "the candela multiplier must be positive");
    const int nv = n.count("the number of vertical angles", 1, 1801);
    const int nh = n.count("the number of horizontal angles", 1, 3601);
    web.type = PhotometricType(n.count("the photometric type", 1, 3));
    const int units = n.count("the units type", 1, 2);
    const double unit = units == 1 ? 0.3048 : 1.0;
    const double width = n.number("the width"), length = n.number("the length"),
                 height = n.number("the height");
    web.round = width < 0 || length < 0;
    web.width = std::fabs(width) * unit;
    web.length = std::fabs(length) * unit;
    web.height = std::fabs(height) * unit;
    const size_t ballast_line = n.line();
    const double ballast = n.number("the ballast factor");
    if (!(ballast > 0)) n.fail(ballast_line, "the ballast factor must be positive");
    const size_t second_line = n.line();
    const double second = n.number(version >= 2019   ? "the file generation type"
                                   : version >= 2002 ? "the future-use field"
                                                     : "the ballast-lamp photometric factor");
    if (version < 2002 && !(second > 0))
        n.fail(second_line, "the ballast-lamp photometric factor must be positive");
    n.number("the input watts");
    auto angles = [&](std::vector<double>& out, int count, const char* what, const char* fault) {
        for (int i = 0; i < count; ++i) {
            const size_t line = n.line();
            out.push_back(n.number(what));
            if (i > 0 && !(out.back() > out[out.size() - 2])) n.fail(line, fault);
        }
    };
    angles(web.vertical, nv, "a vertical angle", "vertical angles are not ascending");
    angles(web.horizontal, nh, "a horizontal angle", "horizontal angles are not ascending");
    // Candela in the file times every multiplier the format defines.
    const double scale = multiplier * ballast * (version < 2002 ? second : 1.0);
    web.candela.reserve(size_t(nv) * size_t(nh));
    for (int i = 0; i < nv * nh; ++i) {
        const size_t line = n.line();
        const double c = n.number("a candela value");
        if (c < 0) n.fail(line, "a candela value is negative");
        web.candela.push_back(c * scale);
    }
    if (!n.done()) n.fail(n.line(), "text after the last candela value");
    web.lamp_lumens = lumens > 0 ? lumens * lamps : 0;
    web.finish();
    return web;
}

PhotometricWeb read_ies(const std::string& path) {
    return read_ies_text(read_file(path, "IES file"), path);
}

}  // namespace radsim
