// Progress and cancel for the C++ API of shrec (see shrec/shrec.hpp).
#pragma once

#include "rust/cxx.h"

namespace shrec {

// Receives (stage, fraction in [0, 1]) while an extraction or a remesh runs,
// on the thread that called it, at least every 20 ms (the last report again
// inside a long stage). Returning false cancels the run, which then throws
// shrec::Cancelled (message "cancelled") at once. An exception thrown here
// ends the run with that exception's message.
class ProgressSink {
public:
  virtual ~ProgressSink() = default;
  virtual bool report(rust::Str stage, double fraction) = 0;
};

}  // namespace shrec
