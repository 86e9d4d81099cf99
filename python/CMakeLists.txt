# The `flotilla` Python module: the pure-Python package (flotilla/) and its C++ core
# flotilla._core (pybind11 over sim/, policy/ and the evaluation), laid out together in
# <build>/python so that PYTHONPATH=<build>/python imports it. Debian's python3 (with
# python3-numpy) builds and runs it; never DDS or LibTorch.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(FLOTILLA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(flotilla_python_core NO_EXTRAS
  src/module.cc src/env_binding.cc src/evaluate_binding.cc src/policy_binding.cc
  src/vec_env_binding.cc)
set_target_properties(flotilla_python_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${FLOTILLA_PYTHON_DIR}/flotilla)
target_link_libraries(flotilla_python_core PRIVATE flotilla_policy flotilla_sim_image)
target_compile_options(flotilla_python_core PRIVATE ${FLOTILLA_WARNINGS})
# The static libraries' symbols stay inside the module: calls between them bind directly
# (no PLT), as in the executables, and nothing clashes with other modules (torch).
target_link_options(flotilla_python_core PRIVATE -Wl,--exclude-libs,ALL)

foreach(f __init__.py metrics.py parallel_env.py spaces.py)
  configure_file(flotilla/${f} ${FLOTILLA_PYTHON_DIR}/flotilla/${f} COPYONLY)
endforeach()

# `cmake --install <build> --component python`: the package into Debian's site-packages.
install(DIRECTORY ${FLOTILLA_PYTHON_DIR}/flotilla
        DESTINATION lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
        COMPONENT python EXCLUDE_FROM_ALL PATTERN "__pycache__" EXCLUDE)

if(BUILD_TESTING)
  # Steps the C++ VecEnv with actions from a file and writes its trace, for the pytest that
  # compares the bindings with it.
  add_executable(flotilla-vec-env-trace tests/vec_env_trace.cc)
  target_link_libraries(flotilla-vec-env-trace PRIVATE flotilla_sim)
  target_compile_options(flotilla-vec-env-trace PRIVATE ${FLOTILLA_WARNINGS})
  add_test(NAME PythonBindingsTest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(PythonBindingsTest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${FLOTILLA_PYTHON_DIR};FLOTILLA_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    LABELS python TIMEOUT 600)
  # Like sim/ and policy/, the module loads neither Cyclone DDS nor torch.
  add_test(NAME LinkRules.PythonModuleLoadsNoDdsNorTorch
           COMMAND sh -c "! ldd '$<TARGET_FILE:flotilla_python_core>' | grep -E 'libddsc|libtorch|libc10'")
endif()
