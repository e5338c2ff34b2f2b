find_package(doctest REQUIRED)
include(doctest)

add_executable(app_tests
  ../core/test_main.cpp
  ../core/allocation_counter.cpp
  test_device_application.cpp
  test_device_commands.cpp
  test_number_text.cpp
  test_stream_schedule.cpp
  test_telemetry_time.cpp
  test_frame_conventions.cpp
  test_settings_store.cpp)
target_include_directories(app_tests PRIVATE "${PROJECT_SOURCE_DIR}/tests/core")
target_link_libraries(app_tests PRIVATE strapdown_app strapdown_mavlink doctest::doctest)
target_compile_definitions(app_tests PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
target_compile_options(app_tests PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
target_link_options(app_tests PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
doctest_discover_tests(app_tests)

# The small receiver of the builds without signing (the ATmega328P's), apart: the application's
# tests are built with MAVLink's receiver, which has the same name.
add_executable(lean_frame_receiver_tests ../core/test_main.cpp ../core/allocation_counter.cpp test_lean_frame_receiver.cpp)
target_include_directories(lean_frame_receiver_tests PRIVATE "${PROJECT_SOURCE_DIR}/tests/core")
target_link_libraries(lean_frame_receiver_tests PRIVATE strapdown_app strapdown_mavlink doctest::doctest)
target_compile_definitions(lean_frame_receiver_tests PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
target_compile_options(lean_frame_receiver_tests PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
target_link_options(lean_frame_receiver_tests PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
doctest_discover_tests(lean_frame_receiver_tests)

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
add_executable(minimal_extras_tests ../core/test_main.cpp ../core/allocation_counter.cpp test_minimal_extras.cpp)
target_include_directories(minimal_extras_tests PRIVATE "${PROJECT_SOURCE_DIR}/tests/core")
target_link_libraries(minimal_extras_tests PRIVATE strapdown_app_minimal_extras strapdown_mavlink doctest::doctest)
target_compile_definitions(minimal_extras_tests PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
target_compile_options(minimal_extras_tests PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
target_link_options(minimal_extras_tests PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
doctest_discover_tests(minimal_extras_tests)
