# Eigen 3.4 comes from the `cmeel-eigen` PyPI package so that no system Eigen is needed: cmeel
# installs it under site-packages/cmeel.prefix, which `python -m cmeel cmake` prints.
find_package(Eigen3 3.4 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  find_package(Python COMPONENTS Interpreter REQUIRED)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
    OUTPUT_VARIABLE _cmeel_prefix
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET
    RESULT_VARIABLE _cmeel_result)
  if(_cmeel_result EQUAL 0 AND _cmeel_prefix)
    list(APPEND CMAKE_PREFIX_PATH "${_cmeel_prefix}")
  endif()
  find_package(Eigen3 3.4 CONFIG QUIET)
endif()
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR "Eigen 3.4 not found. Install it with `pip install cmeel-eigen` "
                      "(or run `make setup`), or pass -DCMAKE_PREFIX_PATH=<prefix with Eigen3Config.cmake>.")
endif()
message(STATUS "Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
