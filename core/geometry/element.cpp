#include "core/geometry/element.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geometry/dee_format.h"

namespace de {

Vec3d sample_tangent(const Element& e, std::size_t k) {
  const std::size_t n = e.samples.size();
  const std::size_t a = (k + 1 < n) ? k : n - 2;
  return normalize(e.samples[a + 1].c - e.samples[a].c);
}

namespace {

std::string where(std::size_t k, const char* field) {
  std::ostringstream s;
  s << "sample " << k << ": " << field;
  return s.str();
}

bool finite(const Sample& s) {
  return isfinite(s.c) && isfinite(s.q1) && isfinite(s.q2) && std::isfinite(s.r1) && std::isfinite(s.r2) &&
         std::isfinite(s.sigma);
}

}  // namespace

std::string check_element(const Element& e, AxisCheck axes) {
  std::ostringstream msg;
  msg.precision(9);
  if (!std::isfinite(e.phi_min) || !std::isfinite(e.phi_max)) {
    msg << "phi_min/phi_max not finite (" << e.phi_min << ", " << e.phi_max << ")";
    return msg.str();
  }
  if (e.phi_min > e.phi_max) {
    msg << "phi_min " << e.phi_min << " > phi_max " << e.phi_max;
    return msg.str();
  }
  if (e.samples.size() < dee::kMinSamplesPerElement) {
    msg << "has " << e.samples.size() << " samples, needs at least " << dee::kMinSamplesPerElement;
    return msg.str();
  }
  for (std::size_t k = 0; k < e.samples.size(); ++k) {
    const Sample& s = e.samples[k];
    if (!finite(s)) return where(k, "a field is NaN or infinite");
    if (std::fabs(s.c.x) > kMaxCoordinate || std::fabs(s.c.y) > kMaxCoordinate || std::fabs(s.c.z) > kMaxCoordinate) {
      msg << where(k, "centre") << " (" << s.c.x << ", " << s.c.y << ", " << s.c.z << ") lies beyond ±" << kMaxCoordinate
          << " cells";
      return msg.str();
    }
    if (s.r1 > kMaxCoordinate || s.r2 > kMaxCoordinate) {
      msg << where(k, s.r1 > kMaxCoordinate ? "r1" : "r2") << " = " << std::max(s.r1, s.r2) << " exceeds " << kMaxCoordinate
          << " cells";
      return msg.str();
    }
    if (s.r1 < 0 || s.r2 < 0) {
      msg << where(k, s.r1 < 0 ? "r1" : "r2") << " is negative (" << (s.r1 < 0 ? s.r1 : s.r2) << ")";
      return msg.str();
    }
    if (s.sigma < 0 || s.sigma > 1) {
      msg << where(k, "sigma") << " = " << s.sigma << " is outside [0, 1]";
      return msg.str();
    }
    if (k > 0 && s.sigma < e.samples[k - 1].sigma) {
      msg << where(k, "sigma") << " = " << s.sigma << " decreases (previous " << e.samples[k - 1].sigma << ")";
      return msg.str();
    }
    if (k + 1 < e.samples.size() && s.c == e.samples[k + 1].c)
      return where(k, "centre") + " equals the next sample's centre (tangent undefined)";
  }
  for (std::size_t k = 0; k < e.samples.size(); ++k) {
    const Sample& s = e.samples[k];
    const Vec3d t = sample_tangent(e, k);
    if (axes == AxisCheck::q1_and_q2) {
      for (const auto& [q, name] : {std::pair{s.q1, "q1"}, std::pair{s.q2, "q2"}}) {
        const double len = length(q);
        if (std::fabs(len - 1) > dee::kAxisTolerance) {
          msg << where(k, name) << " is not a unit vector (length " << len << ")";
          return msg.str();
        }
      }
      const double q12 = std::fabs(dot(s.q1, s.q2));
      if (q12 > dee::kAxisTolerance) {
        msg << where(k, "q1, q2") << " are not orthogonal (|q1·q2| = " << q12 << ")";
        return msg.str();
      }
      const double q2t = std::fabs(dot(s.q2, t));
      if (q2t > dee::kAxisTolerance) {
        msg << where(k, "q2") << " is not perpendicular to the tangent (|q2·t| = " << q2t << ")";
        return msg.str();
      }
    }
    const double q1t = std::fabs(dot(s.q1, t)) / length(s.q1);
    if (q1t > dee::kAxisTolerance) {
      msg << where(k, "q1") << " is not perpendicular to the tangent (|q1·t| = " << q1t << ")";
      return msg.str();
    }
  }
  return {};
}

}  // namespace de
