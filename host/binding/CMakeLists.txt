# strapdown._core: the estimator core bound with nanobind (built by scikit-build-core).
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC core_module.cpp)
target_link_libraries(_core PRIVATE strapdown_core)
install(TARGETS _core LIBRARY DESTINATION strapdown)
