// Seeds for tests on fresh random inputs: a new seed every run, printed so that a failure can
// be repeated with DE_TEST_SEED=<seed>.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <random>

namespace de {

inline std::uint64_t test_seed() {
  static const std::uint64_t seed = [] {
    if (const char* s = std::getenv("DE_TEST_SEED")) return std::uint64_t(std::strtoull(s, nullptr, 10));
    return std::uint64_t(std::random_device{}());
  }();
  static bool printed = false;
  if (!printed) {
    printed = true;
    std::cout << "[ seed     ] DE_TEST_SEED=" << seed << "\n";
  }
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

}  // namespace de
