cmake_minimum_required(VERSION 3.18...4.5)
project(gco VERSION 0.1.0 DESCRIPTION "Generalized cylinders with orientation for overhead construction robots"
        LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(GCO_TOP_LEVEL ON)
else()
  set(GCO_TOP_LEVEL OFF)
endif()

option(GCO_BUILD_TESTS "Build the GoogleTest suite" ${GCO_TOP_LEVEL})
if(DEFINED SKBUILD)
  set(GCO_PYTHON_DEFAULT ON)
else()
  set(GCO_PYTHON_DEFAULT OFF)
endif()
option(GCO_BUILD_PYTHON "Build the pybind11 module gco._core" ${GCO_PYTHON_DEFAULT})
option(GCO_SANITIZE "Build gco and its C++ tests with AddressSanitizer and UBSan" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)  # before any target names CMAKE_INSTALL_INCLUDEDIR
include(cmake/gcoDependencies.cmake)

# Warnings on our own targets only, never on dependencies.
add_library(gco_warnings INTERFACE)
target_compile_options(gco_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-Wall -Wextra -Wpedantic>)

add_library(gco_sanitize INTERFACE)
if(GCO_SANITIZE)
  target_compile_options(gco_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(gco_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------- the library
file(GLOB GCO_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/*.cpp)
file(GLOB GCO_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/include/gco/*.hpp)
add_library(gco STATIC ${GCO_SOURCES} ${GCO_HEADERS})
add_library(gco::gco ALIAS gco)
# DTW's inner loops vectorise only when sqrt need not set errno (its argument is never < 0; the
# result is the correctly rounded root either way).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/dtw.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
set_target_properties(gco PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME gco)
target_compile_features(gco PUBLIC cxx_std_17)
target_include_directories(gco PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Only Eigen is public; KDL, FCL, urdfdom and OMPL stay behind pimpl. console_bridge (urdfdom's
# logger, found with it) is named because robot.cpp takes urdfdom's messages from it.
target_link_libraries(gco
  PUBLIC Eigen3::Eigen
  PRIVATE gco::orocos_kdl gco::ompl fcl ccd urdfdom::urdfdom_model console_bridge::console_bridge
          $<BUILD_INTERFACE:gco_warnings> $<BUILD_INTERFACE:gco_sanitize>)
# toml++ (scene files) is private and used header-only (TOML_HEADER_ONLY in worksite_file.cpp,
# not Debian's shared build): it is needed to build gco, never to link against it.
find_package(tomlplusplus 3 REQUIRED)
get_target_property(GCO_TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(gco SYSTEM PRIVATE $<BUILD_INTERFACE:${GCO_TOMLPP_INCLUDE}>)
# Where `gco:` names in scene files resolve by default: the install's share/gco (not in a
# wheel's build, whose prefix is a temporary directory: gco.worksite passes its own assets).
set(GCO_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/gco)
if(NOT DEFINED SKBUILD)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/worksite_file.cpp PROPERTIES
    COMPILE_DEFINITIONS GCO_INSTALL_ASSETS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gco")
endif()

# ---------------------------------------------------------------- install / export
include(CMakePackageConfigHelpers)
set(GCO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gco)
install(TARGETS gco EXPORT gcoTargets COMPONENT cpp
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY cpp/include/gco DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cpp)
install(EXPORT gcoTargets NAMESPACE gco:: DESTINATION ${GCO_CMAKE_DIR} COMPONENT cpp)
configure_package_config_file(cmake/gcoConfig.cmake.in ${PROJECT_BINARY_DIR}/gcoConfig.cmake
                              INSTALL_DESTINATION ${GCO_CMAKE_DIR}
                              PATH_VARS GCO_DATA_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gcoConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gcoConfig.cmake ${PROJECT_BINARY_DIR}/gcoConfigVersion.cmake
              cmake/gcoDependencies.cmake
        DESTINATION ${GCO_CMAKE_DIR} COMPONENT cpp)
install(DIRECTORY assets/ DESTINATION ${GCO_DATA_INSTALL_DIR} COMPONENT cpp)
install(DIRECTORY data/demos/ DESTINATION ${GCO_DATA_INSTALL_DIR}/demos COMPONENT cpp)

# ---------------------------------------------------------------- python module
if(GCO_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB GCO_BINDINGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${GCO_BINDINGS})
  target_link_libraries(_core PRIVATE gco gco_warnings)
  install(TARGETS _core LIBRARY DESTINATION gco COMPONENT python)
  # A wheel carries the robots, scenes and bundled demonstrations the package defaults to.
  install(DIRECTORY assets/ DESTINATION gco/assets COMPONENT python)
  install(DIRECTORY data/demos/ DESTINATION gco/data/demos COMPONENT python)
  if(NOT SKBUILD)
    # Plain CMake builds drop the module next to the sources, so PYTHONPATH=python works.
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_SOURCE_DIR}/python/gco)
  endif()
endif()

# ---------------------------------------------------------------- tests
if(GCO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
