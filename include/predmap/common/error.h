#pragma once
/// \file error.h
/// \brief The exception type of predmap: every invalid parameter or input raises it, with a
/// message that names the parameter and its value.

#include <sstream>
#include <stdexcept>
#include <string>

namespace predmap {

/// Raised for invalid parameters and inputs. what() names the offending parameter and value.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

namespace detail {
/// Builds "<where>: <name> = <value> <why>" and throws predmap::Error.
template <typename T>
[[noreturn]] void throwInvalid(const char* where, const char* name, const T& value,
                               const char* why) {
  std::ostringstream s;
  s << where << ": " << name << " = " << value << " " << why;
  throw Error(s.str());
}
}  // namespace detail

}  // namespace predmap
