# Read by ctest after the discovered gtest tests: the slow ones (tests/CMakeLists.txt) get the
# label `slow` beside their module's.
if(slow_pb_tests)
  set_tests_properties(${slow_pb_tests} PROPERTIES LABELS "pb;slow")
endif()
if(slow_dem_tests)
  set_tests_properties(${slow_dem_tests} PROPERTIES LABELS "dem;slow")
endif()
