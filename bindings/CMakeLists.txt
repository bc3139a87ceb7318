# The Python module mpe._core, built in-tree into build/python/mpe together
# with the package's Python files, so the tests import it without installing.
if(NOT Python_EXECUTABLE)
  find_program(Python_EXECUTABLE NAMES python3 python)  # the interpreter on PATH
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(MPE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(_core module.cpp)
target_link_libraries(_core PRIVATE libmpe)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MPE_PYTHON_DIR}/mpe)
# The package's Python files, copied whenever one changes.
file(GLOB MPE_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpe/*.py)
set(MPE_PY_COPIES)
foreach(f ${MPE_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${MPE_PYTHON_DIR}/mpe/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${MPE_PYTHON_DIR}/mpe/${name}
    DEPENDS ${f})
  list(APPEND MPE_PY_COPIES ${MPE_PYTHON_DIR}/mpe/${name})
endforeach()
add_custom_target(mpe_python_files ALL DEPENDS ${MPE_PY_COPIES})

# pip install . (scikit-build-core): the package is the module and its Python files.
if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION mpe)
  install(FILES ${MPE_PY_SOURCES} DESTINATION mpe)
endif()

if(MPE_BUILD_TESTS)
  # Two entries, so that ctest -j runs the coarse validation studies beside the rest.
  set(tests ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  add_test(NAME pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider --ignore=${tests}/test_validation.py ${tests})
  # study 6 on its own, so that ctest -j runs it beside the other studies
  add_test(NAME pytest_validation
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -k "not stabilisers" ${tests}/test_validation.py)
  add_test(NAME pytest_stabilisers
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -k stabilisers ${tests}/test_validation.py)
  set_tests_properties(pytest pytest_validation pytest_stabilisers PROPERTIES TIMEOUT 1800
    ENVIRONMENT "PYTHONPATH=${MPE_PYTHON_DIR};OMP_NUM_THREADS=1;MPE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # Seconds measured (2 jobs on 2 cores): ctest -j starts the costliest first
  # when it has no timings of its own yet (a fresh build).
  set_tests_properties(pytest_validation PROPERTIES COST 440)
  set_tests_properties(pytest PROPERTIES COST 160)
  set_tests_properties(pytest_stabilisers PROPERTIES COST 120)
endif()
