#include "server/domain/moving_quality.h"

#include <algorithm>
#include <cmath>

namespace de {

MovingQuality::Choice MovingQuality::choose(const SessionSettings& s) const {
  const double largest = s.moving_scale;
  if (!(s.moving_budget_ms > 0) || !(full_frame_ms_ > 0)) return {largest, s.moving_quality};
  const double fits = std::sqrt(s.moving_budget_ms / full_frame_ms_);
  const double lowest = std::min(kMinScale, largest);
  const double scale = std::clamp(std::round(fits * 16) / 16, lowest, largest);
  if (!(largest > lowest)) return {scale, s.moving_quality};
  const double drop = (largest - scale) / (largest - lowest) * kMaxQualityDrop;
  return {scale, std::max(1, s.moving_quality - int(std::lround(drop)))};
}

void MovingQuality::measured(double scale, double ms) {
  if (!(scale > 0) || !(ms >= 0) || !std::isfinite(ms)) return;
  const double full = ms / (scale * scale);
  full_frame_ms_ = full_frame_ms_ > 0 ? (1 - kSmoothing) * full_frame_ms_ + kSmoothing * full : full;
}

}  // namespace de
