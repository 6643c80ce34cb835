// Where sessions, jobs and the scheduler take the time from: the steady clock when serving, a
// hand-set one in tests (so that idle limits and ages can be checked without waiting).
#pragma once

#include <chrono>

namespace de {

class Clock {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  virtual ~Clock() = default;
  virtual time_point now() const = 0;
};

class SteadyClock final : public Clock {
 public:
  time_point now() const override { return std::chrono::steady_clock::now(); }
};

// The one steady clock a server uses.
inline const Clock& steady_clock() {
  static const SteadyClock clock;
  return clock;
}

}  // namespace de
