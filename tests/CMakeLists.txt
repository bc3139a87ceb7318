find_package(Catch2 2 REQUIRED)
include(Catch)
file(GLOB MPE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mpe_tests ${MPE_TEST_SOURCES})
target_link_libraries(mpe_tests PRIVATE libmpe Catch2::Catch2WithMain)
# test_output.cpp reads frames back with VTK's own reader.
target_link_libraries(mpe_tests PRIVATE VTK::IOXML VTK::CommonDataModel VTK::CommonCore)
# test_cli.cpp runs the mpe program itself.
add_dependencies(mpe_tests mpe)
target_compile_definitions(mpe_tests PRIVATE
  MPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MPE_BINARY_DIR="${PROJECT_BINARY_DIR}")
# Physics tests run for seconds to minutes; ctest -j2 spreads them over the
# cores, one OpenMP thread each (oversubscribed OpenMP threads spin at barriers).
# Their scratch files go under the build tree (TMPDIR, which
# std::filesystem::temp_directory_path() reads): two builds' suites run at
# once (build and build-asan) do not remove each other's runs.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
# Under the sanitizers the physics tests run 3-5 times slower.
if(MPE_SANITIZE)
  set(MPE_TEST_TIMEOUT 4500)
else()
  set(MPE_TEST_TIMEOUT 900)
endif()
catch_discover_tests(mpe_tests PROPERTIES TIMEOUT ${MPE_TEST_TIMEOUT} ENVIRONMENT OMP_NUM_THREADS=1
                     ENVIRONMENT_MODIFICATION TMPDIR=set:${CMAKE_CURRENT_BINARY_DIR}/tmp)

# A project outside this tree finds the installed package and links mpe::mpe.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)

# pip install . into a fresh venv, then the README's first Python script.
if(MPE_BUILD_PYTHON)
  add_test(NAME pip_install_readme_example
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pip_install.py ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/pip_install)
  # COST: a fresh build has no timings of its own, and ctest -j starts the
  # costliest first, so that this one does not run alone at the end.
  set_tests_properties(pip_install_readme_example PROPERTIES TIMEOUT 900 COST 180
    ENVIRONMENT "OMP_NUM_THREADS=1;CMAKE_BUILD_PARALLEL_LEVEL=2")
endif()
