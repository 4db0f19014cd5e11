#pragma once

// A few tests verify figures on large inputs (a million samples, several runs, quality comparisons): under
// AddressSanitizer they cost tens of seconds each and find nothing new there, since lighter tests run the same code
// paths under the sanitizers. The release build runs them in full.
#include <gtest/gtest.h>

#if defined(__SANITIZE_ADDRESS__)
#define MESHLOD_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MESHLOD_TEST_SANITIZED 1
#endif
#endif

#ifdef MESHLOD_TEST_SANITIZED
#define MESHLOD_SKIP_UNDER_SANITIZERS() \
  GTEST_SKIP() << "a numeric check on a large input: the release build runs it, lighter tests cover its code here"
#else
#define MESHLOD_SKIP_UNDER_SANITIZERS() static_cast<void>(0)
#endif
