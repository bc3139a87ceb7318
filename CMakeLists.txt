cmake_minimum_required(VERSION 3.25)
project(mpe VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Programs land in build/bin (the mpe command, the test runner).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(MPE_BUILD_TESTS "Build the Catch2 test suite" ON)
option(MPE_BUILD_CLI "Build the mpe command-line program" ON)
option(MPE_BUILD_PYTHON "Build the Python module in-tree (build/python)" ON)
# The pair loops gain about a fifth from the building processor's
# instruction set (fused multiply-add, 32 vector registers): measured 0.77
# -> 0.61 us·core per particle-step. OFF for a library that must run on
# other processors than the one that builds it.
option(MPE_NATIVE "Compile libmpe for the building machine's processor (-march=native)" ON)

# AddressSanitizer and UndefinedBehaviorSanitizer over everything built here
# (README, "Sanitizers"). The Python module is left out: python would need
# the sanitizer's runtime preloaded.
option(MPE_SANITIZE "Build with -fsanitize=address,undefined (a separate build directory)" OFF)
if(MPE_SANITIZE)
  set(MPE_BUILD_PYTHON OFF)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)  # Debian's package reports 1.4.2: no version here
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(tomlplusplus REQUIRED)

include(GNUInstallDirs)  # before the targets: their install interface uses its paths
if(MPE_BUILD_TESTS)
  enable_testing()  # before any add_test, bindings/ has one too
endif()
add_subdirectory(libmpe)
if(MPE_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

if(MPE_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# The C++ package (find_package(mpe) -> mpe::mpe); not part of a Python wheel.
if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(EXPORT mpeTargets NAMESPACE mpe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mpe)
  configure_package_config_file(cmake/mpeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mpeConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mpe)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mpeConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mpeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mpeConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mpe)
endif()
