find_package(doctest REQUIRED)
include(doctest)

# One application test program: the tests' main and allocation counter, the given test files,
# linked with the given application library; no exceptions, no RTTI, every allocation counted.
function(strapdown_app_test name library)
  add_executable(${name} ../core/test_main.cpp ../core/allocation_counter.cpp ${ARGN})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/core")
  target_link_libraries(${name} PRIVATE ${library} strapdown_mavlink doctest::doctest)
  target_compile_definitions(${name} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  target_compile_options(${name} PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
  target_link_options(${name} PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  doctest_discover_tests(${name})
endfunction()

strapdown_app_test(app_tests strapdown_app
  test_device_application.cpp
  test_device_commands.cpp
  test_number_text.cpp
  test_stream_schedule.cpp
  test_telemetry_time.cpp
  test_frame_conventions.cpp
  test_settings_store.cpp)
# The settings record's size the native build has stored since version 4, known for CMake's default
# variants (both estimators, the radio, the in-use calibrations, signing): test_settings_store.cpp.
if(STRAPDOWN_ESTIMATORS STREQUAL "all" AND STRAPDOWN_RADIO STREQUAL "wireless" AND STRAPDOWN_IN_USE STREQUAL "full")
  target_compile_definitions(app_tests PRIVATE STRAPDOWN_STORED_SETTINGS_SIZE=648)
else()
  target_compile_definitions(app_tests PRIVATE STRAPDOWN_STORED_SETTINGS_SIZE=0)
endif()

# The small receiver of the builds without signing (the ATmega328P's), apart: the application's
# tests are built with MAVLink's receiver, which has the same name.
strapdown_app_test(lean_frame_receiver_tests strapdown_app test_lean_frame_receiver.cpp)

# The application with firmware/app/extras/minimal (what the ATmega328P answers), natively: the same
# sources as strapdown_app, that one include folder changed.
get_target_property(STRAPDOWN_APP_SOURCES strapdown_app SOURCES)
list(TRANSFORM STRAPDOWN_APP_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/firmware/app/")
add_library(strapdown_app_minimal_extras STATIC ${STRAPDOWN_APP_SOURCES})
target_include_directories(strapdown_app_minimal_extras PUBLIC "${PROJECT_SOURCE_DIR}/firmware"
                           "${PROJECT_SOURCE_DIR}/firmware/app/estimators/${STRAPDOWN_ESTIMATORS}"
                           "${PROJECT_SOURCE_DIR}/firmware/app/radio/${STRAPDOWN_RADIO}"
                           "${PROJECT_SOURCE_DIR}/firmware/app/in_use/${STRAPDOWN_IN_USE}"
                           "${PROJECT_SOURCE_DIR}/firmware/app/extras/minimal"
                           "${PROJECT_SOURCE_DIR}/firmware/app/signing/mavlink"
                           "${PROJECT_SOURCE_DIR}/firmware/app/read_only/ram")
target_link_libraries(strapdown_app_minimal_extras PUBLIC strapdown_core strapdown_protocol strapdown_mavlink)
target_compile_definitions(strapdown_app_minimal_extras PRIVATE EIGEN_NO_MALLOC)
target_compile_options(strapdown_app_minimal_extras PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
strapdown_app_test(minimal_extras_tests strapdown_app_minimal_extras test_minimal_extras.cpp)
