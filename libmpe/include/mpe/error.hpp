#pragma once
// Error types: bad input (a case, a key, an argument) versus a run that failed.
#include <stdexcept>
#include <string>

namespace mpe {

// Bad input: names the offending key or value and the accepted range.
// The command line exits with status 2 on it; nothing has run.
struct CaseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A stop asked for (RunOptions::stop, Ctrl-C) during the relaxation before
// t = 0: the Solver is not built and nothing has been written.
struct Stopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The simulation itself failed (non-finite state, particle left the domain,
// an output could not be written).
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace mpe
