# Tests of the distributed extraction, run under mpirun with 1, 2, 3, 4 and 8 ranks on this one
# machine (oversubscribed: more ranks than cores). Every rank runs every test; each test does
# its collective work first and compares after, so a failing rank cannot leave the others
# waiting in a collective.
add_executable(de_mpi_tests distributed_extraction_test.cpp communicator_test.cpp mpi_test_main.cpp)
target_link_libraries(de_mpi_tests PRIVATE de_extract GTest::gtest)
find_program(DE_MPIRUN mpirun REQUIRED)
foreach(ranks 1 2 3 4 8)
  add_test(NAME mpi_extraction_${ranks}_ranks
           COMMAND ${DE_MPIRUN} --oversubscribe --bind-to none -np ${ranks} $<TARGET_FILE:de_mpi_tests> --gtest_brief=1)
  # Root may run them (CI containers); ranks that wait yield their core to the others (and are
  # not bound to one, so each may use both threads); no cross-memory attach, which containers
  # forbid.
  set_tests_properties(mpi_extraction_${ranks}_ranks PROPERTIES TIMEOUT 900
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_mpi_yield_when_idle=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
endforeach()
