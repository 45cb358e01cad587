include(GoogleTest)

# One executable per kind of test; ctest labels them so `ctest -L unit` runs the fast ones.
function(hopper_test_suite name label)
  # The unit tests mirror the source folders (tests/unit/dem/ for dem/, ...).
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE hopper_client_lib hopper_service hopper_store hopper_proto hopper_dem hopper_analysis GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests
                             ${CMAKE_CURRENT_SOURCE_DIR}/${label} ${PROJECT_SOURCE_DIR}/dem/src)
  target_compile_definitions(${name} PRIVATE HOPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

hopper_test_suite(unit_tests unit)
hopper_test_suite(verification_tests verification)
hopper_test_suite(regression_tests regression)
hopper_test_suite(integration_tests integration)
if(TARGET integration_tests)
  target_compile_definitions(integration_tests PRIVATE HOPPER_BINARY="$<TARGET_FILE:hopper>"
    HOPPER_SERVER_BINARY="$<TARGET_FILE:hopper-server>"
    HOPPER_WORKER_BINARY="$<TARGET_FILE:hopper-worker>")
  add_dependencies(integration_tests hopper hopper-server hopper-worker)
  target_link_libraries(integration_tests PRIVATE PkgConfig::HTTPLIB)  # the dashboard's client
  if(HOPPER_SANITIZE)
    target_compile_definitions(integration_tests PRIVATE HOPPER_SANITIZED_BUILD)
  endif()
endif()

# The tree's C++ and proto files as .clang-format says (a fast check, with the unit tests).
add_test(NAME format.clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format)
set_tests_properties(format.clang_format PROPERTIES LABELS unit)

# The install rules put each file where deploy/README.md says, and the container's runtime stage
# names every library package the programs load (both read the Release tree's programs).
add_test(NAME install.layout
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_layout.cmake)
# The container ships Release programs: a sanitized build's also load ASan's and UBSan's runtimes.
if(NOT HOPPER_SANITIZE)
  add_test(NAME container.runtime_packages
           COMMAND ${PROJECT_SOURCE_DIR}/deploy/container/check-runtime-packages
                   ${PROJECT_BINARY_DIR})
  set_tests_properties(container.runtime_packages PROPERTIES LABELS unit)
endif()
# The Kubernetes manifests against Kubernetes' schemas (npm's kubernetes-models, fetched once into
# the build tree); skipped, with the reason, without node, npm or kubectl.
add_test(NAME k8s.manifests
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/k8s/validate-manifests ${PROJECT_BINARY_DIR}/k8s-validate)
set_tests_properties(install.layout k8s.manifests PROPERTIES LABELS unit)
set_tests_properties(k8s.manifests PROPERTIES SKIP_RETURN_CODE 77)

# `hopper run --vtk` read back with VTK's own readers (python3-vtk9), skipped, with the reason,
# without them. It runs the client program, so it runs with the integration tests.
if(TARGET hopper)
  add_test(NAME paraview.frames
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview/read_frames.sh $<TARGET_FILE:hopper>)
  set_tests_properties(paraview.frames PROPERTIES LABELS "integration;paraview"
                       SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# The dashboard in Debian's chromium, driven by playwright-core (npm, fetched once into the build
# tree): skipped, with the reason, without chromium, node or npm. Real processes and a browser, so
# it runs with the integration tests. Release only: it tests the page, whose server side the
# sanitized tree tests in dashboard_test.cpp; its six runs would take minutes under the sanitizers.
if(TARGET hopper-worker AND TARGET hopper-server AND TARGET hopper AND NOT HOPPER_SANITIZE)
  add_test(NAME dashboard.browser
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/run-browser-test ${PROJECT_BINARY_DIR})
  set_tests_properties(dashboard.browser PROPERTIES LABELS "integration;dashboard"
                       SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# Tests of whole deployments, as scripts that exit 77 (skipped, with the reason) where they cannot
# run.
# Workers started only by Slurm (a single-node cluster set up by the test): needs root and Debian's
# slurm-wlm and munge (scripts/install-deps), and says why it skips without them. Real processes
# and timing, so it runs with the integration tests, alone.
if(TARGET hopper-worker AND TARGET hopper-server AND TARGET hopper)
  add_test(NAME slurm.workers_from_sbatch
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/workers_from_sbatch.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(slurm.workers_from_sbatch PROPERTIES LABELS "integration;slurm"
                       SKIP_RETURN_CODE 77 TIMEOUT 600)
  # Three hosts as network namespaces joined by veth pairs, TLS, a link cut mid-job: needs root.
  add_test(NAME netns.several_hosts
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns/several_hosts.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(netns.several_hosts PROPERTIES LABELS "integration;netns"
                       SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
