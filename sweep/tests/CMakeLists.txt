file(GLOB DST_SWEEP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sweep_tests ${DST_SWEEP_TESTS})
target_link_libraries(sweep_tests PRIVATE dst_sweep GTest::gtest_main)
# The tests also reach the internal headers (sweep/src/*.hpp).
target_include_directories(sweep_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
# Tests that write files (fixtures, fake runners) find their inputs here.
target_compile_definitions(sweep_tests PRIVATE DST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(sweep_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
