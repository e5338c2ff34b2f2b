# The portable estimator core. The same sources build for the boards (PlatformIO), for the
# virtual board, for the tests and for the Python binding, with the strictest flags everywhere.
add_library(strapdown_core STATIC
  compensation.cpp
  aqua.cpp
  low_pass.cpp
  rest_bias_estimator.cpp
  magnetic_disturbance.cpp
  thermal_gyro_bias.cpp
  hard_iron_learning.cpp
  aqua_kalman_filter.cpp
  multiplicative_kalman_filter.cpp)
target_include_directories(strapdown_core PUBLIC "${PROJECT_SOURCE_DIR}/firmware")
# The core's constant images in ordinary memory (the AVR builds select read_only/flash instead).
target_include_directories(strapdown_core PRIVATE "${PROJECT_SOURCE_DIR}/firmware/core/read_only/ram")
target_link_libraries(strapdown_core PUBLIC Eigen3::Eigen)
set_target_properties(strapdown_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# No heap: Eigen asserts if anything in the core would allocate (checked by the tests, which
# build with assertions on and also count every malloc/new).
target_compile_definitions(strapdown_core PRIVATE EIGEN_NO_MALLOC)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(strapdown_core PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
endif()
