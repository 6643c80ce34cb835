// Shared by the rendering tests: one Embree device, and small helpers to build scenes.
#pragma once

#include <vector>

#include "core/geometry/element.h"
#include "core/render/embree_device.h"

namespace de {

inline EmbreeDevice& test_device() {
  static EmbreeDevice device;
  return device;
}

inline std::vector<const Element*> pointers(const std::vector<Element>& elements) {
  std::vector<const Element*> p;
  for (const Element& e : elements) p.push_back(&e);
  return p;
}

}  // namespace de
