# A missing test tool stops the configure with the package to install, not CMake's own message.
find_package(GTest QUIET)
if(NOT GTest_FOUND)
  message(FATAL_ERROR "GoogleTest is missing: apt-get install libgtest-dev libgmock-dev "
                      "(or scripts/install-deps.sh; -DBLENDTILE_BUILD_TESTS=OFF builds without the tests)")
endif()
include(GoogleTest)

set(BLENDTILE_TESTDATA_DIR ${CMAKE_BINARY_DIR}/testdata)

# One test binary for everything, as the suites share helpers and a main.
file(GLOB_RECURSE BLENDTILE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(blendtile_tests ${BLENDTILE_TEST_SOURCES})
# core/src too: some tests check internal parts (the deflater) against plain references.
target_include_directories(blendtile_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(blendtile_tests PRIVATE blendtile_core blendtile_recipe blendtile_server PkgConfig::libpng ZLIB::ZLIB ZLIB::ZLIB
  GTest::gtest_main)
target_compile_definitions(blendtile_tests PRIVATE
  BLENDTILE_TESTDATA_DEFAULT="${BLENDTILE_TESTDATA_DIR}"
  BLENDTILE_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
  BLENDTILE_CLI_PATH="$<TARGET_FILE:blendtile>"
  BLENDTILE_SERVER_PATH="$<TARGET_FILE:blendtile-server>")
add_dependencies(blendtile_tests blendtile blendtile-server)

# The real photographs and textures come from a Debian package; fetched once per build tree.
add_test(NAME fetch_test_images
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/fetch-test-images.sh ${BLENDTILE_TESTDATA_DIR})
set_tests_properties(fetch_test_images PROPERTIES FIXTURES_SETUP testdata)

gtest_discover_tests(blendtile_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED testdata TIMEOUT 600)

# The README's examples, run as written.
add_test(NAME readme_examples
  COMMAND ${PROJECT_SOURCE_DIR}/tests/readme_examples.sh ${PROJECT_SOURCE_DIR}/README.md
          $<TARGET_FILE_DIR:blendtile> $<TARGET_FILE:blendtile-server> ${BLENDTILE_TESTDATA_DIR})
set_tests_properties(readme_examples PROPERTIES FIXTURES_REQUIRED testdata TIMEOUT 300)

# Embedding: install into a fresh prefix and build a consumer against it. Sanitizer trees are left
# out: their binaries need the sanitizer runtimes, which neither a consumer nor the container has.
if(BLENDTILE_SANITIZE STREQUAL "")
  add_test(NAME install_consumer
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
  # The container's runtime stage has every library the (unsanitized) binaries load.
  add_test(NAME deploy_runtime_libraries
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/runtime_libs_test.sh
            ${PROJECT_SOURCE_DIR}/scripts/install-deps.sh --runtime $<TARGET_FILE:blendtile-server>
            $<TARGET_FILE:blendtile> $<TARGET_FILE:blendtile_oiio>)
  # The slim image: the binaries without the module, on the list without OpenImageIO.
  add_test(NAME deploy_runtime_libraries_slim
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/runtime_libs_test.sh
            ${PROJECT_SOURCE_DIR}/scripts/install-deps.sh --runtime-slim
            $<TARGET_FILE:blendtile-server> $<TARGET_FILE:blendtile>)
  # 180 s of bench/soak.sh's mixed load (the 10-minute run is `bench/soak.sh 600`). The memory
  # outside the caches swings by some 4 MiB over a minute and settles over the first few: windows
  # of 15 s (a 60 s run) saw up to 6.9 % "growth" from that alone, windows of 45 s (180 s) up to
  # 3.8 %, against the soak's 8 %. Memory growth means little under a sanitizer's allocator, so
  # the plain tree only.
  add_test(NAME soak_180s
    COMMAND ${PROJECT_SOURCE_DIR}/bench/soak.sh 180 $<TARGET_FILE:blendtile-server>
            $<TARGET_FILE:blendtile>)
  set_tests_properties(soak_180s PROPERTIES TIMEOUT 480 RUN_SERIAL TRUE)
endif()

# docker/compose.yaml's topology run natively: nginx in front of two replicas on one data directory.
add_test(NAME deploy_topology
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/topology_test.sh $<TARGET_FILE:blendtile-server>
          $<TARGET_FILE:blendtile> ${PROJECT_SOURCE_DIR}/docker/nginx.conf)
set_tests_properties(deploy_topology PROPERTIES TIMEOUT 300)

# The playground in headless Chromium; its screenshot is kept in artifacts/ of the build tree.
add_test(NAME browser_playground
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/playground_test.sh ${CMAKE_BINARY_DIR}/browser-test
          $<TARGET_FILE:blendtile-server> ${BLENDTILE_TESTDATA_DIR}
          ${CMAKE_BINARY_DIR}/artifacts/playground.png)
set_tests_properties(browser_playground PROPERTIES FIXTURES_REQUIRED testdata TIMEOUT 300)

# /metrics passes promtool, and the README lists every metric family.
add_test(NAME deploy_metrics
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/metrics_test.sh $<TARGET_FILE:blendtile-server>
          ${PROJECT_SOURCE_DIR}/README.md)

# A full and a read-only data directory (a tmpfs in a private mount namespace): 507 and 503.
add_test(NAME deploy_storage_faults
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/storage_faults_test.sh $<TARGET_FILE:blendtile-server>
          $<TARGET_FILE:blendtile>)
# Exit 77: no mount namespace can be had here (a container), said in the test's output.
set_tests_properties(deploy_storage_faults PROPERTIES SKIP_RETURN_CODE 77)

# What docker/ promises, checked as text (quick, no engine needed).
add_test(NAME deploy_dockerfile
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/dockerfile_test.sh ${PROJECT_SOURCE_DIR})

# The same for real with a container engine: both images, the README's first command on a bare
# Debian and the compose topology (scripts/docker-test.sh). Some 20 minutes on 2 cores, so
# scripts/test.sh leaves the label out and .ci/run calls the script itself once: `ctest -L docker`.
add_test(NAME docker COMMAND ${PROJECT_SOURCE_DIR}/scripts/docker-test.sh)
set_tests_properties(docker PROPERTIES LABELS docker SKIP_RETURN_CODE 77 TIMEOUT 3600 RUN_SERIAL TRUE)
