#pragma once
// The check of the bounded arguments (issue 26): a call outside its documented range throws
// std::invalid_argument, one line naming the argument, its value and the range; any other
// exception (std::bad_alloc before the bounds existed) or none at all is a failure.
#include <gtest/gtest.h>

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace gco::test {

/// `call` must throw std::invalid_argument whose message holds every fragment, on one line.
template <typename Call>
void expect_invalid(Call&& call, std::initializer_list<std::string> fragments) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    for (const std::string& f : fragments) {
      EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected std::invalid_argument, got another exception: " << e.what();
  }
}

}  // namespace gco::test
