// The test kit's check of error messages: bad input must get an error that names what was
// wrong, so a test of it checks the message, not only the exception's type.
//
//   EXPECT_TRUE(ThrowsNaming<std::invalid_argument>([&] { SO3d::from_matrix(M); },
//                                                   {"SO3::from_matrix", "not orthonormal"}));
//
// Small on purpose (gtest and the standard library only): files that need nothing else of the
// kit include it alone.
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace liekit_test {

// What the catch clauses of ThrowsNaming report, as non-template functions: one copy serves
// every callable (compile time).
inline ::testing::AssertionResult MessageNames(std::string_view what,
                                               std::initializer_list<std::string_view> parts) {
  for (const std::string_view part : parts) {
    if (what.find(part) == std::string_view::npos) {
      return ::testing::AssertionFailure()
             << "the message \"" << what << "\" does not name \"" << part << "\"";
    }
  }
  return ::testing::AssertionSuccess();
}
inline ::testing::AssertionResult OtherOutcome(const char* other) {
  if (other == nullptr) return ::testing::AssertionFailure() << "no exception";
  return ::testing::AssertionFailure() << "another exception: " << other;
}

// Success when f() throws an E whose what() contains every one of parts; otherwise a failure
// that says what happened instead (no exception, another exception, a part missing).
template <class E, class F>
::testing::AssertionResult ThrowsNaming(F&& f, std::initializer_list<std::string_view> parts) {
  try {
    std::forward<F>(f)();
  } catch (const E& e) {
    return MessageNames(e.what(), parts);
  } catch (const std::exception& e) {
    return OtherOutcome(e.what());
  } catch (...) {
    return OtherOutcome("not derived from std::exception");
  }
  return OtherOutcome(nullptr);
}

}  // namespace liekit_test
