# A downstream project: finds the installed gco package and links gco::gco.
cmake_minimum_required(VERSION 3.18...4.5)
project(gco_examples LANGUAGES CXX)

find_package(gco CONFIG REQUIRED)

file(GLOB examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*.cpp)
foreach(source ${examples})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE gco::gco)
  # the installed scenes, robots and demonstrations (share/gco)
  target_compile_definitions(${name} PRIVATE GCO_DATA_DIR="${gco_DATA_DIR}")
endforeach()
