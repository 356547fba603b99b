#pragma once
// Paces the control loop. Controller time is always tick * period; the clock only decides whether
// the loop waits for the wall clock (realtime: absolute-deadline sleeps on CLOCK_MONOTONIC, so
// jitter does not accumulate) or runs as fast as the bus answers (lockstep: darwin-sim advances its
// physics by one period per BULK_READ).
#include <time.h>

#include <cstdint>

namespace darwin::controller::app {

enum class ClockMode { Realtime, Lockstep };

class TickClock {
 public:
  TickClock(ClockMode mode, double period_s) : mode_(mode), period_ns_(static_cast<std::int64_t>(period_s * 1e9)) {
    clock_gettime(CLOCK_MONOTONIC, &next_);
  }
  // Blocks until the start of the next tick (realtime) or returns at once (lockstep). Returns the
  // number of whole periods the loop was late by (0 when on time) so overruns can be counted.
  int wait_next() {
    if (mode_ == ClockMode::Lockstep) return 0;
    advance(next_, period_ns_);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    const std::int64_t late_ns = to_ns(now) - to_ns(next_);
    if (late_ns > period_ns_) {
      // Badly late: skip the missed deadlines instead of bursting to catch up.
      const std::int64_t missed = late_ns / period_ns_;
      advance(next_, missed * period_ns_);
      return static_cast<int>(missed);
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) != 0) {
    }
    return 0;
  }
  ClockMode mode() const { return mode_; }

 private:
  static std::int64_t to_ns(const timespec& t) { return t.tv_sec * 1'000'000'000LL + t.tv_nsec; }
  static void advance(timespec& t, std::int64_t ns) {
    const std::int64_t total = to_ns(t) + ns;
    t.tv_sec = total / 1'000'000'000LL;
    t.tv_nsec = total % 1'000'000'000LL;
  }
  ClockMode mode_;
  std::int64_t period_ns_;
  timespec next_{};
};

}  // namespace darwin::controller::app
