// The Embree device: one per process, shared by every scene. Owns the handle, and turns
// Embree's error callback into exceptions at the call sites that check.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace de {

class EmbreeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class EmbreeDevice {
 public:
  // config: Embree's device configuration string (e.g. "threads=2"); empty: the environment's
  // kConfigVariable if set (the tests force each ISA with it: "isa=avx2"), else Embree's defaults.
  explicit EmbreeDevice(const std::string& config = {});
  static constexpr const char* kConfigVariable = "DE_EMBREE_CONFIG";
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice get() const { return device_; }
  // Throws EmbreeError naming `what` if Embree reported an error since the last check.
  void check(const char* what) const;
  // Bytes Embree holds now (its memory monitor): BVHs and the buffers it allocated.
  std::int64_t bytes_in_use() const { return bytes_.load(std::memory_order_relaxed); }

 private:
  static bool monitor(void* self, ssize_t bytes, bool post);
  RTCDevice device_ = nullptr;
  std::atomic<std::int64_t> bytes_{0};
};

}  // namespace de
