// Invariant checks, as pbrt-v4's CHECK / DCHECK: RADSIM_CHECK always, and
// RADSIM_DCHECK in debug and sanitizer builds only (RADSIM_DCHECKS, set by
// CMake), where they cost what they cost. A failed check is a bug: it prints
// the condition and where it failed, and aborts.
#pragma once
#include <cstdio>
#include <cstdlib>

namespace radsim::detail {
[[noreturn]] inline void check_failed(const char* cond, const char* what, const char* file,
                                      int line) {
    std::fprintf(stderr, "radsim: internal check failed at %s:%d: %s (%s)\n", file, line, cond,
                 what);
    std::abort();
}
}  // namespace radsim::detail

#define RADSIM_CHECK(cond, what) \
    ((cond) ? (void)0 : ::radsim::detail::check_failed(#cond, what, __FILE__, __LINE__))

#ifdef RADSIM_DCHECKS
#define RADSIM_DCHECK(cond, what) RADSIM_CHECK(cond, what)
#define RADSIM_DCHECK_ENABLED 1
#else
#define RADSIM_DCHECK(cond, what) ((void)0)
#define RADSIM_DCHECK_ENABLED 0
#endif
