#pragma once
// The command-line conventions every predmap program shares: one argument reader whose
// numbers must parse completely, be finite and lie in a stated range (so that no option can
// make a run endless or a cast undefined), and the main() wrapper that turns any error into
// one line on stderr and exit status 2.
#include <predmap/common/error.h>

#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace predmap_apps {

/// "OPTION = 'TEXT' ..." errors for a number that does not parse, has trailing junk, is not
/// finite, or lies outside [min, max].
double parseNumber(const std::string& option, const std::string& text, double min, double max);
/// The same for a whole number (no fraction, no exponent that leaves one).
long long parseInteger(const std::string& option, const std::string& text, long long min,
                       long long max);

/// Reads argv left to right. Every accessor throws predmap::Error naming the option.
class ArgReader {
public:
  ArgReader(int argc, char** argv) : args_(argv + 1, argv + (argc > 0 ? argc : 1)) {}
  bool done() const { return i_ >= args_.size(); }
  /// The next argument (an option name or a positional argument).
  const std::string& next() { return args_[i_++]; }
  /// The next argument as the value of `option`.
  const std::string& value(const std::string& option);
  double number(const std::string& option, double min, double max) {
    return parseNumber(option, value(option), min, max);
  }
  long long integer(const std::string& option, long long min, long long max) {
    return parseInteger(option, value(option), min, max);
  }
  /// n numbers: n separate arguments or one comma-separated argument ("x,y,z").
  std::vector<double> numbers(const std::string& option, int n, double min, double max);

private:
  std::vector<std::string> args_;
  std::size_t i_ = 0;
};

/// Whether argv asks for help (-h or --help anywhere).
bool wantsHelp(int argc, char** argv);

/// Runs body() and returns its exit status; an exception becomes "PROGRAM: error: WHAT" on
/// stderr and status 2.
template <typename Body>
int runMain(const char* program, Body&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", program);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
  }
  return 2;
}

}  // namespace predmap_apps
