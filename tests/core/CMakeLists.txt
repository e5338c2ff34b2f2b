find_package(doctest REQUIRED)

add_executable(core_tests
  test_main.cpp
  allocation_counter.cpp
  test_quaternion.cpp
  test_compensation.cpp
  test_aqua.cpp
  test_low_pass.cpp
  test_rest_bias_estimator.cpp
  test_magnetic_disturbance.cpp
  test_sample_checks.cpp
  test_thermal_gyro_bias.cpp
  test_hard_iron_learning.cpp
  test_aqua_kalman_filter.cpp
  test_multiplicative_kalman_filter.cpp)
target_link_libraries(core_tests PRIVATE strapdown_core doctest::doctest)
target_compile_definitions(core_tests PRIVATE EIGEN_NO_MALLOC DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
target_compile_options(core_tests PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
# Every malloc/calloc/realloc from the statically linked core goes through the counter.
target_link_options(core_tests PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

include(doctest)
doctest_discover_tests(core_tests)

