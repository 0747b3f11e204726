find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so areas build in parallel and fail apart.
file(GLOB GCO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${GCO_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE gco GTest::gtest_main gco_warnings gco_sanitize)
  target_compile_definitions(${name} PRIVATE GCO_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
                                             GCO_DEMOS_DIR="${PROJECT_SOURCE_DIR}/data/demos")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# KDL is the reference the Eigen chain is checked against.
target_link_libraries(test_robot_kdl PRIVATE gco::orocos_kdl urdfdom::urdfdom_model)
# The URDF tests install their own console_bridge handler (urdfdom's logger).
target_link_libraries(test_robot PRIVATE console_bridge::console_bridge)

# A downstream project must find the installed package and link gco::gco.
add_test(NAME downstream_find_package
         COMMAND ${CMAKE_COMMAND}
                 -DGCO_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DGCO_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream
                 -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
                 -P ${PROJECT_SOURCE_DIR}/tests/cmake/downstream.cmake)
set_tests_properties(downstream_find_package PROPERTIES TIMEOUT 600)
