# MAVLink 2 for the firmware and the host, generated at build time by mavgen from one schema:
# pymavlink's own common.xml (and what it includes) plus this project's dialect, strapdown.xml —
# by generate_mavlink.py, which the PlatformIO builds run too (pio_mavlink.py). Nothing generated
# is committed or edited.
find_package(Python COMPONENTS Interpreter REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import os, pymavlink; print(os.path.join(os.path.dirname(pymavlink.__file__), 'dialects', 'v20'))"
  OUTPUT_VARIABLE PYMAVLINK_DIALECTS OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _pymavlink_result ERROR_QUIET)
if(NOT _pymavlink_result EQUAL 0 OR NOT EXISTS "${PYMAVLINK_DIALECTS}/common.xml")
  message(FATAL_ERROR "pymavlink not found for ${Python_EXECUTABLE}: install it with `pip install pymavlink` "
                      "(or run `make setup`); its message definitions generate the MAVLink code.")
endif()

set(MAVLINK_GENERATED "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(MAVLINK_C_HEADER "${MAVLINK_GENERATED}/c/strapdown/mavlink.h")
set(MAVLINK_PYTHON "${MAVLINK_GENERATED}/strapdown_dialect.py")
add_custom_command(
  OUTPUT "${MAVLINK_C_HEADER}" "${MAVLINK_PYTHON}"
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/generate_mavlink.py" "${MAVLINK_GENERATED}"
          --python-module "${MAVLINK_PYTHON}"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/strapdown.xml" "${CMAKE_CURRENT_SOURCE_DIR}/generate_mavlink.py"
  COMMENT "Generating MAVLink C headers and Python module (generate_mavlink.py: mavgen)"
  VERBATIM)
add_custom_target(strapdown_mavlink_generated DEPENDS "${MAVLINK_C_HEADER}" "${MAVLINK_PYTHON}")

# The generated headers, as a system include (their style is not ours to warn about).
add_library(strapdown_mavlink INTERFACE)
target_include_directories(strapdown_mavlink SYSTEM INTERFACE "${MAVLINK_GENERATED}/c")
add_dependencies(strapdown_mavlink strapdown_mavlink_generated)

# The protocol edge of the firmware: conventions converted, messages packed.
add_library(strapdown_protocol STATIC telemetry_frames.cpp mavlink_state.cpp received_frame.cpp)
target_include_directories(strapdown_protocol PUBLIC "${PROJECT_SOURCE_DIR}/firmware")
target_link_libraries(strapdown_protocol PUBLIC strapdown_core strapdown_mavlink)
set_target_properties(strapdown_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(strapdown_protocol PRIVATE EIGEN_NO_MALLOC)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(strapdown_protocol PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
endif()
set(STRAPDOWN_MAVLINK_PYTHON "${MAVLINK_PYTHON}" PARENT_SCOPE)
