# Installs BUILD_DIR into a fresh prefix and checks that every file deploy/README.md names is
# there: run by ctest as install.layout.
set(prefix "${BUILD_DIR}/install-layout-test")
file(REMOVE_RECURSE "${prefix}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}"
                RESULT_VARIABLE failed OUTPUT_QUIET)
if(failed)
  message(FATAL_ERROR "cmake --install failed")
endif()
foreach(path bin/hopper bin/hopper-server bin/hopper-worker
             lib/systemd/system/hopper-server.service lib/systemd/system/hopper-worker@.service
             share/hopper/slurm/hopper-workers.sbatch share/hopper/slurm/single-node-cluster
             share/hopper/tokens.example share/hopper/scenes/anand2008-base.yaml
             share/hopper/scenes/demo.sweep.yaml)
  if(NOT EXISTS "${prefix}/${path}")
    message(FATAL_ERROR "cmake --install left out ${path}")
  endif()
endforeach()
execute_process(COMMAND "${prefix}/bin/hopper" --version RESULT_VARIABLE failed OUTPUT_QUIET)
if(failed)
  message(FATAL_ERROR "the installed hopper does not run")
endif()
file(REMOVE_RECURSE "${prefix}")
message(STATUS "every file is installed where deploy/README.md says")
