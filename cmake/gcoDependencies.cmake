# Finds what gco links, for the build tree and for installed gcoConfig.cmake alike.
# Debian's orocos_kdl config gives a bare library name, not an imported target:
# wrap it as gco::orocos_kdl so the exported static library can name it.
include(CMakeFindDependencyMacro)

find_dependency(Eigen3 3.3 NO_MODULE)
find_dependency(orocos_kdl)
find_dependency(ccd)
find_dependency(fcl)
find_dependency(urdfdom)
find_dependency(ompl)

if(NOT TARGET gco::orocos_kdl)
  find_library(GCO_OROCOS_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} orocos-kdl
               HINTS "${orocos_kdl_DIR}/../.." "${orocos_kdl_DIR}/../../..")
  if(NOT GCO_OROCOS_KDL_LIBRARY)
    message(FATAL_ERROR "gco: orocos_kdl was found but its library (orocos-kdl) was not")
  endif()
  add_library(gco::orocos_kdl INTERFACE IMPORTED)
  set_target_properties(gco::orocos_kdl PROPERTIES
    INTERFACE_LINK_LIBRARIES "${GCO_OROCOS_KDL_LIBRARY};Eigen3::Eigen"
    INTERFACE_INCLUDE_DIRECTORIES "${orocos_kdl_INCLUDE_DIRS}")
endif()

# Debian's OMPL 1.5 config gives variables, not an imported target: wrap them as gco::ompl.
if(NOT TARGET gco::ompl)
  add_library(gco::ompl INTERFACE IMPORTED)
  set_target_properties(gco::ompl PROPERTIES
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}"
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}")
endif()
