// How a session answers a moving camera within a frame-time budget (protocol/session.md, "Frame
// pacing"): remote viewers (trame, ParaViewWeb, Brayns) answer with lower quality while the view
// moves; here the session measures what its frames cost and chooses the moving frame's
// resolution scale, and with it the JPEG quality, so that render and encoding fit the budget.
//
// A frame's cost grows with its pixels, so the estimate kept is the cost of a full-size frame
// (a frame at scale s costs about s² of it), smoothed over the frames measured. A frame also
// waits in the scheduler's queue while other sessions' frames render (16 orbiting clients on two
// cores), and that wait is part of what the user sees, so it is smoothed too and taken off the
// budget first: the scale that fits is √((budget − wait) / cost), rounded to sixteenths (so that
// a cost that wavers does not reallocate the framebuffer every frame) and held within
// [kMinScale, moving_scale]. When every session does this, each renders smaller as more of them
// move, and the round of all their frames shrinks with it. Below the largest scale the JPEG
// quality is lowered with it, by up to kMaxQualityDrop.
#pragma once

#include "protocol/cpp/session_messages.h"

namespace de {

class MovingQuality {
 public:
  // An eighth: 16 sessions moving at once on two cores then fit a round of all their frames in
  // the budget (a quarter left each frame waiting ~80 ms behind the others at the 99th percentile).
  static constexpr double kMinScale = 0.125;
  static constexpr int kMaxQualityDrop = 20;
  static constexpr double kSmoothing = 0.5;  // weight of the newest measurement

  struct Choice {
    double scale = 1;
    int quality = 60;
  };

  // For the next moving frame. Without a budget (moving_budget_ms 0) or before anything is
  // measured: moving_scale and moving_quality as set.
  Choice choose(const SessionSettings& s) const;
  // A frame at `scale` took `ms` (render and encoding).
  void measured(double scale, double ms);
  // A moving frame waited `ms` in the queue before it started.
  void waited(double ms);
  // What a frame at `scale` is expected to take (0: nothing measured yet).
  double expected_ms(double scale) const { return full_frame_ms_ * scale * scale; }
  // The cost changes with the scene and the settings: start measuring afresh.
  void forget() {
    full_frame_ms_ = wait_ms_ = 0;
    waited_any_ = false;
  }

 private:
  double full_frame_ms_ = 0;  // estimated cost of a full-size frame; 0: unknown
  double wait_ms_ = 0;        // estimated wait in the queue
  bool waited_any_ = false;
};

}  // namespace de
