#include "server/domain/moving_quality.h"

#include <algorithm>
#include <cmath>

namespace de {

MovingQuality::Choice MovingQuality::choose(const SessionSettings& s) const {
  const double largest = s.moving_scale;
  if (!(s.moving_budget_ms > 0) || !(full_frame_ms_ > 0)) return {largest, s.moving_quality};
  const double fits = std::sqrt(std::max(0.0, s.moving_budget_ms - wait_ms_) / full_frame_ms_);
  const double lowest = std::min(kMinScale, largest);
  const double scale = std::clamp(std::round(fits * 16) / 16, lowest, largest);
  if (!(largest > lowest)) return {scale, s.moving_quality};
  const double drop = (largest - scale) / (largest - lowest) * kMaxQualityDrop;
  return {scale, std::max(1, s.moving_quality - int(std::lround(drop)))};
}

namespace {
// The newest measurement weighs kSmoothing; the first one is taken as it is.
double smoothed(double estimate, double sample, bool first) {
  return first ? sample : (1 - MovingQuality::kSmoothing) * estimate + MovingQuality::kSmoothing * sample;
}
}  // namespace

void MovingQuality::measured(double scale, double ms) {
  if (!(scale > 0) || !(ms >= 0) || !std::isfinite(ms)) return;
  full_frame_ms_ = smoothed(full_frame_ms_, ms / (scale * scale), !(full_frame_ms_ > 0));
}

void MovingQuality::waited(double ms) {
  if (!(ms >= 0) || !std::isfinite(ms)) return;
  wait_ms_ = smoothed(wait_ms_, ms, !waited_any_);
  waited_any_ = true;
}

}  // namespace de
