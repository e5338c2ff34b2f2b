# The device application: portable (no board header, no heap), built for every platform.
add_library(strapdown_app STATIC device_application.cpp device_commands.cpp gyro_calibration.cpp message_signing.cpp
            number_text.cpp outbox.cpp parameter_protocol.cpp parameter_table.cpp status_text.cpp
            stream_schedule.cpp string_parameters.cpp settings_store.cpp)
# The estimators the application carries (estimator_bank.hpp): both natively; the 8-bit AVR build
# selects firmware/app/estimators/aqua_kf instead (firmware/platform/avr/Makefile).
set(STRAPDOWN_ESTIMATORS "all" CACHE STRING "firmware/app/estimators/<choice>: all or aqua_kf")
# Likewise the radio settings (firmware/app/radio/<choice>/radio_settings.hpp): the AVR has none.
set(STRAPDOWN_RADIO "wireless" CACHE STRING "firmware/app/radio/<choice>: wireless or wired")
# And the calibrations kept true in use (firmware/app/in_use/<choice>/in_use_calibration.hpp): not on the AVR.
set(STRAPDOWN_IN_USE "full" CACHE STRING "firmware/app/in_use/<choice>: full or none")
# And what the application answers beyond the set every board keeps (firmware/app/extras/<choice>/
# device_extras.hpp): all of it but on the ATmega328P, whose build (minimal) tests/app builds natively too.
set(STRAPDOWN_EXTRAS "full" CACHE STRING "firmware/app/extras/<choice>: full or minimal")
target_include_directories(strapdown_app PUBLIC "${PROJECT_SOURCE_DIR}/firmware"
                                                "${PROJECT_SOURCE_DIR}/firmware/app/estimators/${STRAPDOWN_ESTIMATORS}"
                                                "${PROJECT_SOURCE_DIR}/firmware/app/radio/${STRAPDOWN_RADIO}"
                                                "${PROJECT_SOURCE_DIR}/firmware/app/in_use/${STRAPDOWN_IN_USE}"
                                                "${PROJECT_SOURCE_DIR}/firmware/app/extras/${STRAPDOWN_EXTRAS}"
                                                # message signing (none: the ATmega328P)
                                                "${PROJECT_SOURCE_DIR}/firmware/app/signing/mavlink"
                                                # constant tables and texts: in ordinary memory (flash: the AVR)
                                                "${PROJECT_SOURCE_DIR}/firmware/app/read_only/ram")
target_link_libraries(strapdown_app PUBLIC strapdown_core strapdown_protocol strapdown_mavlink)
set_target_properties(strapdown_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(strapdown_app PRIVATE EIGEN_NO_MALLOC)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(strapdown_app PRIVATE ${STRAPDOWN_WARNINGS} -fno-exceptions -fno-rtti)
endif()
