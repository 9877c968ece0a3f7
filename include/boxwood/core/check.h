#pragma once
/// \file check.h
/// Invariant checks for bugs (not user errors). BOXWOOD_CHECK is always on;
/// BOXWOOD_DCHECK only in debug builds.
#include <cstdio>
#include <cstdlib>

#define BOXWOOD_CHECK(cond)                                                              \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            std::fprintf(stderr, "%s:%d: internal check failed: %s\n", __FILE__, __LINE__, \
                         #cond);                                                         \
            std::abort();                                                                \
        }                                                                                \
    } while (0)

#ifndef NDEBUG
#define BOXWOOD_DCHECK(cond) BOXWOOD_CHECK(cond)
#else
#define BOXWOOD_DCHECK(cond) ((void)0)
#endif
