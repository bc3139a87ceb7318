include(${PROJECT_SOURCE_DIR}/cmake/builtin_plugins.cmake)
file(GLOB MPE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB_RECURSE MPE_PLUGIN_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/*.cpp)
mpe_generate_plugin_list(${CMAKE_CURRENT_BINARY_DIR}/builtin_plugins.cpp ${MPE_PLUGIN_SOURCES})

# The sources' fingerprint, the key of the relaxed states a build caches
# (regenerated whenever a source of the library changes).
file(GLOB_RECURSE MPE_ALL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${PROJECT_SOURCE_DIR}/plugins/*.cpp ${PROJECT_SOURCE_DIR}/plugins/*.hpp)
string(TOUPPER "${CMAKE_BUILD_TYPE}" MPE_BUILD_TYPE_UPPER)
set(MPE_SOURCE_ID_EXTRA "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${MPE_BUILD_TYPE_UPPER}} native=${MPE_NATIVE}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/source_id.cpp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/source_id.cpp
          "-DEXTRA=${MPE_SOURCE_ID_EXTRA}" -P ${PROJECT_SOURCE_DIR}/cmake/source_id.cmake
  DEPENDS ${MPE_ALL_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/source_id.cmake
  COMMENT "Fingerprinting libmpe's sources" VERBATIM)

# The library target is libmpe (file libmpe.a); the executable target is mpe.
add_library(libmpe STATIC ${MPE_CORE_SOURCES} ${MPE_PLUGIN_SOURCES}
            ${CMAKE_CURRENT_BINARY_DIR}/builtin_plugins.cpp ${CMAKE_CURRENT_BINARY_DIR}/source_id.cpp)
add_library(mpe::mpe ALIAS libmpe)
set_target_properties(libmpe PROPERTIES OUTPUT_NAME mpe EXPORT_NAME mpe)
target_include_directories(libmpe PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(libmpe PUBLIC cxx_std_20)
target_link_libraries(libmpe
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE nanoflann::nanoflann tomlplusplus::tomlplusplus
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_options(libmpe PRIVATE -Wall -Wextra)
if(MPE_SANITIZE)  # a program linking the installed library needs the runtimes too
  target_link_options(libmpe INTERFACE -fsanitize=address,undefined)
endif()
if(MPE_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MPE_HAS_MARCH_NATIVE)
  if(MPE_HAS_MARCH_NATIVE)
    target_compile_options(libmpe PRIVATE -march=native)
  endif()
endif()
# Motion laws run once a step: kept free of fused multiply-adds, a law
# written in Python gives the built-in one's numbers bit for bit.
file(GLOB MPE_MOTION_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/motions/*.cpp)
set_source_files_properties(${MPE_MOTION_SOURCES} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

if(MPE_BUILD_CLI)
  add_executable(mpe app/main.cpp)
  target_link_libraries(mpe PRIVATE libmpe)
  target_compile_definitions(mpe PRIVATE MPE_VERSION="${PROJECT_VERSION}")
  install(TARGETS mpe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The still-water table of the README, one row per stabilisation choice.
  add_executable(mpe_still_water app/still_water_study.cpp)
  target_link_libraries(mpe_still_water PRIVATE libmpe)
endif()

if(NOT SKBUILD)
  install(TARGETS libmpe EXPORT mpeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/mpe DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
