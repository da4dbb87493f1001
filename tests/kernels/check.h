// Minimal assertion helpers for the C++ kernel unit tests (tests/kernels/test_*.cpp).
// Each test program returns non-zero when a check fails; tests/test_kernels.py compiles and runs them.
#pragma once
#include <cmath>
#include <cstdio>

static int g_failures = 0;
static int g_checks = 0;

#define CHECK(cond) do { ++g_checks; if (!(cond)) { ++g_failures; \
  std::printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond); } } while (0)

// relative closeness |a-b| <= rtol*max(|b|, atol_floor)
#define CHECK_REL(a, b, rtol) do { ++g_checks; double _a = (a), _b = (b); \
  double _d = std::fabs(_a - _b), _s = std::fabs(_b) > 1e-300 ? std::fabs(_b) : 1.0; \
  if (!(_d <= (rtol) * _s)) { ++g_failures; \
  std::printf("FAIL %s:%d: %s = %.12g vs %s = %.12g (rel err %.3g > %.3g)\n", __FILE__, __LINE__, \
  #a, _a, #b, _b, _d / _s, (double)(rtol)); } } while (0)

#define CHECK_ABS(a, b, atol) do { ++g_checks; double _a = (a), _b = (b); \
  if (!(std::fabs(_a - _b) <= (atol))) { ++g_failures; \
  std::printf("FAIL %s:%d: %s = %.12g vs %s = %.12g (abs err %.3g > %.3g)\n", __FILE__, __LINE__, \
  #a, _a, #b, _b, std::fabs(_a - _b), (double)(atol)); } } while (0)

inline int check_summary(const char* name) {
  std::printf("%s: %d checks, %d failures\n", name, g_checks, g_failures);
  return g_failures == 0 && g_checks > 0 ? 0 : 1;
}
