#include "core/output_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace radsim {

namespace {

// strerror's text in the lower case of our messages: "no space left on device".
std::string reason(int err) {
    std::string s = std::strerror(err);
    if (!s.empty()) s[0] = char(std::tolower(static_cast<unsigned char>(s[0])));
    return s;
}

std::runtime_error write_error(const std::string& shown, int err) {
    return std::runtime_error(shown + ": cannot write the file (" + reason(err) + ")");
}

// Writes `data` to `path` and syncs it, so that a full disk shows here and not
// after the rename; a failure removes `path` and names `shown`.
void write_bytes(const std::string& path, const std::string& data, const std::string& shown) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) throw write_error(shown, errno);
    const char* p = data.data();
    size_t left = data.size();
    int err = 0;
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            err = errno;
            break;
        }
        p += n;
        left -= size_t(n);
    }
    if (err == 0 && ::fsync(fd) != 0 && errno != EINVAL)
        err = errno;  // EINVAL: a file that cannot sync
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) {
        ::unlink(path.c_str());
        throw write_error(shown, err);
    }
}

}  // namespace

std::string temp_path_for(const std::string& path) {
    return path + ".tmp." + std::to_string(::getpid());
}

void commit_file(const std::string& tmp, const std::string& path) {
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int err = errno;
        std::remove(tmp.c_str());
        throw write_error(path, err);
    }
}

void write_file_atomic(const std::string& path, const std::string& data) {
    const std::string tmp = temp_path_for(path);
    write_bytes(tmp, data, path);
    commit_file(tmp, path);
}

namespace {

constexpr char kStagingPrefix[] = ".radsim-staging-";

// The pid of a staging directory's name, or 0 when the name is not exactly
// the prefix and a decimal pid.
pid_t staging_pid(const std::string& name) {
    const size_t n = sizeof kStagingPrefix - 1;
    if (name.size() <= n || name.size() > n + 10 || name.compare(0, n, kStagingPrefix) != 0)
        return 0;
    long long pid = 0;
    for (size_t i = n; i < name.size(); ++i) {
        if (name[i] < '0' || name[i] > '9') return 0;
        pid = pid * 10 + (name[i] - '0');
    }
    if (name[n] == '0' || pid > INT_MAX) return 0;  // not how the pid was written
    return pid_t(pid);
}

}  // namespace

std::vector<std::string> remove_dead_staging(const std::string& dir) {
    std::vector<std::string> removed;
    DIR* d = ::opendir(dir.c_str());
    if (!d) return removed;
    std::vector<std::string> dead;
    while (const dirent* ent = ::readdir(d)) {
        const std::string name = ent->d_name;
        const pid_t pid = staging_pid(name);
        if (pid <= 0 || pid == ::getpid()) continue;
        struct stat st;
        if (::lstat((dir + "/" + name).c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) continue;
        if (::kill(pid, 0) != 0 && errno == ESRCH) dead.push_back(name);
    }
    ::closedir(d);
    for (const std::string& name : dead) {
        std::error_code ec;
        std::filesystem::remove_all(dir + "/" + name, ec);  // does not follow links inside
        if (!ec) removed.push_back(name);
    }
    return removed;
}

OutputSet::OutputSet(const std::string& dir)
    : dir_(dir), staging_(dir + "/" + kStagingPrefix + std::to_string(::getpid())) {
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);  // a set of this process that was never cleaned up
    if (::mkdir(staging_.c_str(), 0777) != 0)
        throw std::runtime_error(dir + ": cannot write the outputs (" + reason(errno) + ")");
}

OutputSet::~OutputSet() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
}

void OutputSet::write(const std::string& name, const std::string& data) {
    write_bytes(staging_ + "/" + name, data, dir_ + "/" + name);
    if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.push_back(name);
}

void OutputSet::commit(const std::vector<std::string>& stale) {
    for (const std::string& name : names_) {
        const std::string to = dir_ + "/" + name;
        if (std::rename((staging_ + "/" + name).c_str(), to.c_str()) != 0)
            throw write_error(to, errno);
    }
    for (const std::string& name : stale)
        if (std::find(names_.begin(), names_.end(), name) == names_.end())
            ::unlink((dir_ + "/" + name).c_str());
    ::rmdir(staging_.c_str());
    committed_ = true;
}

}  // namespace radsim
