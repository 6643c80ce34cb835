// GoogleTest under mpirun: MPI starts before the first test (Communicator::world()), and every
// rank reports its own failures.
#include <gtest/gtest.h>

#include "approx/comm/communicator.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  de::Communicator::world();
  return RUN_ALL_TESTS();
}
