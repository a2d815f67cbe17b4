# Unit tests (*_test.cpp, label unit) and physics validation (*_validation.cpp,
# label validation; DST_VALIDATION_SCALE=small shrinks them for CI).
file(GLOB DST_ENGINE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(engine_tests ${DST_ENGINE_UNIT_TESTS})
target_link_libraries(engine_tests PRIVATE dst_engine GTest::gtest_main)
target_include_directories(engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_include_directories(engine_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(engine_tests PRIVATE ${HDF5_C_LIBRARIES})
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

file(GLOB DST_ENGINE_VALIDATION CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_validation.cpp)
if(DST_ENGINE_VALIDATION)
  add_executable(engine_validation ${DST_ENGINE_VALIDATION})
  target_link_libraries(engine_validation PRIVATE dst_engine GTest::gtest_main)
  gtest_discover_tests(engine_validation DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)
endif()

# The memory estimate against a real run's heap peak: its own executable, since it
# replaces the global operator new to track the peak (label unit).
add_executable(engine_memory_tests ${CMAKE_CURRENT_SOURCE_DIR}/memory_estimate_check.cpp)
target_link_libraries(engine_memory_tests PRIVATE dst_engine GTest::gtest_main)
target_include_directories(engine_memory_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
gtest_discover_tests(engine_memory_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
