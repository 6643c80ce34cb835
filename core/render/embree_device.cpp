#include "core/render/embree_device.h"

#include <cstdlib>

namespace de {

namespace {

const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

}  // namespace

EmbreeDevice::EmbreeDevice(const std::string& config_in) {
  std::string config = config_in;
  if (config.empty())
    if (const char* from_environment = std::getenv(kConfigVariable)) config = from_environment;
  device_ = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!device_)
    throw EmbreeError("Embree: cannot create a device" + (config.empty() ? std::string() : " with \"" + config + "\"") + ": " +
                      std::string(error_name(rtcGetDeviceError(nullptr))));
  rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeDevice::monitor, this);
}

bool EmbreeDevice::monitor(void* self, ssize_t bytes, bool) {
  static_cast<EmbreeDevice*>(self)->bytes_.fetch_add(std::int64_t(bytes), std::memory_order_relaxed);
  return true;  // never refuses an allocation
}

EmbreeDevice::~EmbreeDevice() { rtcReleaseDevice(device_); }

void EmbreeDevice::check(const char* what) const {
  const RTCError e = rtcGetDeviceError(device_);
  if (e != RTC_ERROR_NONE) throw EmbreeError(std::string("Embree: ") + what + ": " + error_name(e));
}

}  // namespace de
