// CHECK (always on) and DCHECK (debug builds) for invariants that must never fail.
#pragma once

#include <cstdio>
#include <cstdlib>

#define IBR_CHECK(cond)                                                             \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

#define IBR_CHECK_OP(a, op, b)                                                                   \
  do {                                                                                           \
    auto _va = (a);                                                                              \
    auto _vb = (b);                                                                              \
    if (!(_va op _vb)) {                                                                         \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s %s %s (%g vs %g)\n", __FILE__, __LINE__, #a, \
                   #op, #b, static_cast<double>(_va), static_cast<double>(_vb));                 \
      std::abort();                                                                              \
    }                                                                                            \
  } while (0)

#ifdef NDEBUG
#define IBR_DCHECK_OP(a, op, b) \
  do {                          \
  } while (0)
#else
#define IBR_DCHECK_OP(a, op, b) IBR_CHECK_OP(a, op, b)
#endif
