# Installs gco into a fresh prefix, then configures, builds and runs examples/cpp against it.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "downstream check failed (${rc}): ${ARGV}")
  endif()
endfunction()

run(${CMAKE_COMMAND} --install ${GCO_BUILD_DIR} --prefix ${prefix} --component cpp)
run(${CMAKE_COMMAND} -S ${GCO_SOURCE_DIR}/examples/cpp -B ${WORK_DIR}/build -G ${CMAKE_GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run(${WORK_DIR}/build/01_forward_kinematics ${prefix}/share/gco/urdf/kuka_kr120r2500pro.urdf)
run(${WORK_DIR}/build/02_plan ${prefix}/share/gco/urdf/kuka_kr120r2500pro.urdf)
# the scene and the demonstrations read by the C++ loaders from the installed share/gco
run(${WORK_DIR}/build/03_from_files)
