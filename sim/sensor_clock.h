// SPDX-License-Identifier: Apache-2.0
// A free-running clock of one part of the cell (the wrist sensor's sampling, VAL II's trajectory cycle): the
// paper's "not synchronized and operate at different sampling rates" (design §2, docs/cell.md "Clocks").
//
// Tick k falls at  phase + k * period * (1 + rate_error) + jitter,  in simulated seconds. The rate error is the
// clock's constant error against true time (drawn per trial by the cell, in parts per million); the jitter is drawn
// per tick from the clock's own stream, Gaussian with jitter_stddev, either
//  - accumulating (a free-running loop that starts each period when the last one ended: the phase walks), or
//  - not (a timer interrupt off a crystal: each tick wobbles about its nominal time, the phase stays put).
// No allocation; next() and advance() neither allocate nor throw.
#pragma once

#include <cmath>
#include <cstdint>

#include "sim/rng.h"

namespace armmon::sim {

/// How a part's clock errs; all zero is an ideal clock (the `ideal` timing's).
struct ClockSettings {
  double rate_error_bound_ppm = 0;  ///< the rate error is drawn uniform in +-this, parts per million; >= 0
  double jitter_stddev = 0;         ///< s, standard deviation of each tick's (or period's) jitter; >= 0
  bool jitter_accumulates = false;  ///< true: a period's jitter shifts every later tick (free-running loop)
};

class TickClock {
 public:
  /// @param period s, > 0; @param phase s, the first tick's nominal time; @param rate_error dimensionless (1e-6 is
  /// one ppm); @param stream the jitter's own generator (one normal() draw per tick when jitter_stddev > 0).
  /// An ideal 1 s clock (a placeholder until assigned).
  TickClock() noexcept : TickClock(1, 0, 0, ClockSettings{}, Rng(0)) {}
  TickClock(double period, double phase, double rate_error, const ClockSettings& settings, Rng stream) noexcept
      : period_(period * (1 + rate_error)), phase_(phase), jitter_(settings.jitter_stddev),
        accumulates_(settings.jitter_accumulates), rng_(stream) {
    next_ = phase_ + draw();
  }

  /// s: when the next tick falls.
  double next() const noexcept { return next_; }
  /// Moves on to the following tick. Ticks stay in order: a jitter that would reach back before the previous tick
  /// is cut there (it never does at the documented sizes: 0.2 ms against 16 ms).
  void advance() noexcept {
    ++index_;
    const double previous = next_;
    if (accumulates_) {
      walk_ += draw();
      next_ = phase_ + static_cast<double>(index_) * period_ + walk_;
    } else {
      next_ = phase_ + static_cast<double>(index_) * period_ + draw();
    }
    if (next_ <= previous) next_ = previous + 0.5 * period_;
  }
  std::uint64_t index() const noexcept { return index_; }
  /// s, the clock's true period (nominal times (1 + rate error)).
  double period() const noexcept { return period_; }

 private:
  double draw() noexcept { return jitter_ > 0 ? jitter_ * rng_.normal() : 0.0; }

  double period_, phase_, jitter_;
  bool accumulates_;
  Rng rng_;
  std::uint64_t index_ = 0;
  double next_ = 0;
  double walk_ = 0;
};

}  // namespace armmon::sim
