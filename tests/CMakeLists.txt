include(GoogleTest)

# With CMAKE_UNITY_BUILD these two keep their own translation unit: their file-local helpers
# share names (and differ) with those of test_double_layer.cpp and test_pressure_law.cpp.
set_source_files_properties(dem/test_world.cpp pb/test_finite_pair.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# The `slow` label: tests of several seconds each (whole assemblies, case runs). `ctest -LE slow`
# is the fast loop (under a minute on two cores); `ctest` runs everything, as CI does. A gtest
# test is slow by its name in these lists (gtest filter patterns).
set(SLOW_PB "FinitePair.LongParallelPlateletsMatchTheExact1dSolutionAtTheCentre")
set(SLOW_DEM "DoubleLayerEnergy.ContactFilterChangesNoBitUnderCompression:\
DoubleLayerEnergy.CandidateFilterChangesNoBit:DoubleLayerEnergy.DampedAssemblyComesToRest:\
DoubleLayerEnergy.UndampedAssemblyConservesEnergy:DoubleLayerEnergy.SkinChangesNoBit:\
DoubleLayerPair.SettlesAtThePbHalfGap:DoubleLayerMultipleTimeSteps.RestartMidHoldIsBitIdentical:\
DoubleLayerDirect.TabulatedLawMatchesDirectSolvesInTheStack:Fluids/ParallelStack.*")

# Physics tests of src/pb against independent oracles (closed forms, published values,
# quadrature of the first integral, asymptotes).
add_executable(test_pb
  pb/test_electrolyte.cpp
  pb/test_zz_exact.cpp
  pb/test_plate_pair.cpp
  pb/test_stern.cpp
  pb/test_van_der_waals.cpp
  pb/test_pressure_law.cpp
  pb/test_semi_empirical.cpp
  pb/test_finite_pair.cpp
)
target_link_libraries(test_pb PRIVATE claydem_pb GSL::gsl GTest::gtest_main)
gtest_discover_tests(test_pb TEST_FILTER "-${SLOW_PB}" PROPERTIES LABELS pb DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_pb TEST_FILTER "${SLOW_PB}" TEST_LIST slow_pb_tests
                     PROPERTIES LABELS pb DISCOVERY_TIMEOUT 60)

# The DEM engine: geometry against brute force, neighbour list against O(N^2), dynamics
# against conservation laws and closed forms, restarts bit for bit.
add_executable(test_dem dem/test_geometry.cpp dem/test_neighbor.cpp dem/test_world.cpp
  dem/test_output.cpp dem/test_generation.cpp dem/test_double_layer.cpp dem/test_pair_kernel.cpp)
target_link_libraries(test_dem PRIVATE claydem_dem PkgConfig::HDF5 GSL::gsl GTest::gtest_main)
# The sanitizer pass runs the longest checks on smaller scenes (tests/scale.hpp).
if(CLAYDEM_SANITIZE)
  target_compile_definitions(test_dem PRIVATE CLAYDEM_SANITIZED)
endif()
target_include_directories(test_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(test_dem TEST_FILTER "-${SLOW_DEM}" PROPERTIES LABELS dem DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_dem TEST_FILTER "${SLOW_DEM}" TEST_LIST slow_dem_tests
                     PROPERTIES LABELS dem DISCOVERY_TIMEOUT 60)
# (gtest_discover_tests cannot pass a list-valued property: the second label is set by a script
# that ctest reads after the discovered tests.)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_SOURCE_DIR}/slow_labels.cmake)

# The command line as a user drives it: exit codes, files written or not, CSV contracts.
add_test(NAME cli_pb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_pb.sh $<TARGET_FILE:claydem>)
set_tests_properties(cli_pb PROPERTIES LABELS "app;slow")
add_test(NAME cli_bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_bench.sh $<TARGET_FILE:claydem>)
set_tests_properties(cli_bench PROPERTIES LABELS app)
add_test(NAME cli_case COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_case.sh $<TARGET_FILE:claydem> ${PROJECT_SOURCE_DIR})
# The longest single test (about 80 s in Release, 480 s under the sanitizers): its COST makes
# ctest -j start it first, so the others fill the other core around it instead of leaving it
# to run alone at the end (ctest has no timings of its own in a fresh build).
set_tests_properties(cli_case PROPERTIES LABELS "app;slow" COST 1000)
# Under the sanitizers (10x slower) the same checks on every 4th fault point and flip.
if(CLAYDEM_SANITIZE)
  set(RELIABILITY_STRIDE 4)
else()
  set(RELIABILITY_STRIDE 1)
endif()
add_test(NAME cli_reliability COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_reliability.sh $<TARGET_FILE:claydem> ${PROJECT_SOURCE_DIR} ${RELIABILITY_STRIDE})
set_tests_properties(cli_reliability PROPERTIES LABELS "app;slow" COST 500)
# A sweep over two MPI ranks against one process, and restarts after SIGKILL (with MPI only).
if(CLAYDEM_HAVE_MPI)
  if(CLAYDEM_SANITIZE)
    set(MPI_TEST_STEPS 2000)  # stages as long as the Release pass's 8000 steps
  else()
    set(MPI_TEST_STEPS 8000)
  endif()
  add_test(NAME cli_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_mpi.sh
           $<TARGET_FILE:claydem> ${MPI_TEST_STEPS})
  # (Open MPI keeps some of its own allocations to the end: not claydem's leaks.)
  set_tests_properties(cli_mpi PROPERTIES LABELS "app;slow" COST 400
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
add_test(NAME clean_checkout COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_clean_checkout.sh $<TARGET_FILE:claydem> ${PROJECT_SOURCE_DIR})
set_tests_properties(clean_checkout PROPERTIES LABELS "app;slow" SKIP_RETURN_CODE 77)
add_test(NAME cli_ensemble COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_ensemble.sh $<TARGET_FILE:claydem>)
set_tests_properties(cli_ensemble PROPERTIES LABELS "app;slow")
# The scripts that run copies of quasi-static-ensemble for hours, with a stand-in for their runs.
add_test(NAME script_ensembles COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_script_ensembles.sh $<TARGET_FILE:claydem> ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(script_ensembles PROPERTIES LABELS "app")
# (A Python script's test runs no claydem code: the sanitizer pass would repeat it unchanged.)
if(NOT CLAYDEM_SANITIZE)
  # (2D solves are minutes under the sanitizers; the kernel's own code is in test_dem there.)
  add_test(NAME cli_pb_kernel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli_pb_kernel.sh $<TARGET_FILE:claydem>)
  set_tests_properties(cli_pb_kernel PROPERTIES LABELS "app;slow")
  add_test(NAME script_check_trends COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/test_script_trends.sh ${PROJECT_SOURCE_DIR}/scripts/check_trends.py)
  set_tests_properties(script_check_trends PROPERTIES LABELS "app;slow")
endif()

# The case library's arithmetic (file handling is covered by cli_case).
add_executable(test_case case/test_case.cpp case/test_fuzz.cpp)
target_link_libraries(test_case PRIVATE claydem_case GTest::gtest_main)
target_compile_definitions(test_case PRIVATE CLAYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_case PROPERTIES LABELS case DISCOVERY_TIMEOUT 60)
