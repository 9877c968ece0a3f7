# The Python package: the nanobind module boxwood._boxwood over the same boxwood_* libraries as the
# CLI, plus the pure-Python package python/boxwood. In a CMake build both land in
# ${CMAKE_BINARY_DIR}/python/boxwood (put ${CMAKE_BINARY_DIR}/python on PYTHONPATH); `pip install .`
# (pyproject.toml, scikit-build-core) installs them as the `boxwood` package.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT nanobind_ROOT)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE nanobind_rc)
  if(NOT nanobind_rc EQUAL 0)
    message(FATAL_ERROR "BOXWOOD_PYTHON: ${Python_EXECUTABLE} has no nanobind (scripts/setup installs it "
                        "into .venv; or pass -DPython_EXECUTABLE=... of a Python with nanobind)")
  endif()
endif()
find_package(nanobind CONFIG REQUIRED)

set(BOXWOOD_PY_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/boxwood)
nanobind_add_module(_boxwood NB_STATIC NOMINSIZE src/module.cpp)  # NOMINSIZE: -O3 like the libraries, not -Os
target_link_libraries(_boxwood PRIVATE boxwood_accel boxwood_io boxwood_render TBB::tbb)
set_target_properties(_boxwood PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BOXWOOD_PY_PACKAGE_DIR})
install(TARGETS _boxwood LIBRARY DESTINATION boxwood COMPONENT python)

if(NOT SKBUILD)
  # The pure-Python files next to the module, so build/python is an importable package.
  file(GLOB py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/boxwood/*.py)
  list(APPEND py_sources ${CMAKE_CURRENT_SOURCE_DIR}/boxwood/py.typed)
  add_custom_target(boxwood_python_files ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory ${BOXWOOD_PY_PACKAGE_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${py_sources} ${BOXWOOD_PY_PACKAGE_DIR}
    DEPENDS ${py_sources} COMMENT "Copying the boxwood Python package to ${BOXWOOD_PY_PACKAGE_DIR}")
  add_dependencies(_boxwood boxwood_python_files)
  # Stubs regenerated on every module build; tests/python checks that the shipped
  # python/boxwood/_boxwood.pyi is the same (refresh it with scripts/update-python-stubs).
  nanobind_add_stub(_boxwood_stub MODULE boxwood._boxwood OUTPUT ${BOXWOOD_PY_PACKAGE_DIR}/_boxwood.pyi
                    PYTHON_PATH ${CMAKE_BINARY_DIR}/python DEPENDS _boxwood boxwood_python_files)

  if(BOXWOOD_BUILD_TESTS)
    add_test(NAME python.pytest
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python.pytest PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BOXWOOD_CLI=$<TARGET_FILE:boxwood>;BOXWOOD_SCENES_DIR=${BOXWOOD_SCENES_DIR};BOXWOOD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endif()
endif()
