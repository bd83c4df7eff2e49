// Whole-or-absent output files (interface.md, "Failure"): write beside the
// target, then rename over it.
#pragma once
#include <string>
#include <vector>

namespace radsim {

// A temporary path in the same directory as `path`.
std::string temp_path_for(const std::string& path);
// Renames `tmp` to `path` atomically; throws std::runtime_error on failure.
void commit_file(const std::string& tmp, const std::string& path);
// Writes `data` to `path` through a temporary file. A failure throws
// std::runtime_error("<path>: cannot write the file (<reason>)"), the reason
// from errno ("no space left on device"), and leaves no temporary behind.
void write_file_atomic(const std::string& path, const std::string& data);

// The files of one run, written together or not at all: each goes to a staging
// directory inside `dir` (`.radsim-staging-<pid>/`), and commit() renames them
// all into `dir` once every one is written. Until then `dir` keeps what it had;
// a set destroyed uncommitted (a failure, a stop) removes its staging directory.
// What runs killed outright (SIGKILL, a power cut) left in `dir`: the staging
// directories `.radsim-staging-<pid>` whose process no longer exists (kill(pid,
// 0) fails with ESRCH). Removes them and returns their names. Only entries of
// exactly that name (the pid in decimal digits, no more) that are directories
// themselves, not symbolic links, are touched; those of live processes stay.
std::vector<std::string> remove_dead_staging(const std::string& dir);

class OutputSet {
  public:
    explicit OutputSet(const std::string& dir);  // `dir` must exist
    ~OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    // Stages `data` as the file `name` (no slash) of the set. Errors name the
    // file at its place in `dir`, as write_file_atomic's do.
    void write(const std::string& name, const std::string& data);
    // Renames every staged file into `dir`, then removes each of `stale` (file
    // names in `dir`) that the set does not rewrite.
    void commit(const std::vector<std::string>& stale = {});

    const std::string& dir() const { return dir_; }

  private:
    std::string dir_, staging_;
    std::vector<std::string> names_;
    bool committed_ = false;
};

}  // namespace radsim
