# Unit tests of the fitter (label unit) and the fit/predict CLI end to end
# (label integration).
file(GLOB DST_FITTER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(dst_fitter_tests ${DST_FITTER_TEST_SOURCES})
target_link_libraries(dst_fitter_tests PRIVATE dst_fitter GTest::gtest_main)
# The committed tables (results/, read only) are inputs of a test of the old layout.
target_compile_definitions(dst_fitter_tests PRIVATE DST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(dst_fitter_tests PROPERTIES LABELS unit)

add_test(NAME fit_cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_fit.sh $<TARGET_FILE:dst>)
set_tests_properties(fit_cli_end_to_end PROPERTIES LABELS integration)
add_test(NAME fit_cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh $<TARGET_FILE:dst>)
set_tests_properties(fit_cli_bad_input PROPERTIES LABELS integration)
