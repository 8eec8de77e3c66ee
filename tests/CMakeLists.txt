# A missing test tool stops the configure with the package to install, not CMake's own message.
find_package(GTest QUIET)
if(NOT GTest_FOUND)
  message(FATAL_ERROR "GoogleTest is missing: apt-get install libgtest-dev libgmock-dev "
                      "(or scripts/install-deps.sh; -DBLENDTILE_BUILD_TESTS=OFF builds without the tests)")
endif()
include(GoogleTest)

set(BLENDTILE_TESTDATA_DIR ${CMAKE_BINARY_DIR}/testdata)

# A test binary per library: tests/core for the maths, tests/io for the file formats, and one for
# the API, the CLI and the server, which share helpers (test_util.h) and a main.
function(blendtile_test_binary name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "" "DIRS;LIBS")
  set(sources)
  foreach(dir ${T_DIRS})
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc)
    list(APPEND sources ${found})
  endforeach()
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BLENDTILE_TESTDATA_DEFAULT="${BLENDTILE_TESTDATA_DIR}"
    BLENDTILE_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
    BLENDTILE_GOLDEN_FILE="${CMAKE_CURRENT_SOURCE_DIR}/golden/hashes.txt"
    BLENDTILE_CLI_PATH="$<TARGET_FILE:blendtile>"
    BLENDTILE_SERVER_PATH="$<TARGET_FILE:blendtile-server>")
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES FIXTURES_REQUIRED testdata TIMEOUT 600)
endfunction()

# The maths. blendtile_io only to read the real photographs the tests start from (test_util.h);
# what the library itself links is the nm check's below.
blendtile_test_binary(blendtile_core_tests DIRS core LIBS blendtile_core blendtile_io)
target_include_directories(blendtile_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
# The file formats; io/src too: some tests check internal parts (the deflater) against plain
# references (zlib's inflate, libpng's reader).
blendtile_test_binary(blendtile_io_tests DIRS io LIBS blendtile_io PkgConfig::libpng PkgConfig::libdeflate ZLIB::ZLIB)
target_include_directories(blendtile_io_tests PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
blendtile_test_binary(blendtile_tests DIRS api cli server golden
  LIBS blendtile_io blendtile_recipe blendtile_server)
add_dependencies(blendtile_tests blendtile blendtile-server)

# The maths library links no file format library: no libpng, zlib, libdeflate or OpenImageIO
# symbol in it, defined or undefined.
add_test(NAME core_links_no_file_format
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/core/no_format_symbols.sh
          $<TARGET_FILE:blendtile_core> $<TARGET_FILE:blendtile_io>)

# The real photographs and textures come from a Debian package; fetched once per build tree.
add_test(NAME fetch_test_images
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/fetch-test-images.sh ${BLENDTILE_TESTDATA_DIR})
set_tests_properties(fetch_test_images PROPERTIES FIXTURES_SETUP testdata)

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

# Peak resident memory of a 16-megapixel tile, in the CLI and in the server (one upload, and
# concurrent uploads). Plain builds only: a sanitizer's shadow memory and quarantine are not the program's.
if(BLENDTILE_SANITIZE STREQUAL "")
  add_test(NAME memory_tile_peak_rss
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/memory/tile_peak_rss_test.sh $<TARGET_FILE:blendtile>)
  add_test(NAME memory_server_ceiling
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/memory/server_memory_ceiling_test.sh
            $<TARGET_FILE:blendtile> $<TARGET_FILE:blendtile-server>)
  add_test(NAME memory_server_upload_peak
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/memory/server_upload_peak_test.sh
            $<TARGET_FILE:blendtile> $<TARGET_FILE:blendtile-server>)
  set_tests_properties(memory_tile_peak_rss memory_server_ceiling memory_server_upload_peak
    PROPERTIES LABELS memory TIMEOUT 600 RUN_SERIAL TRUE)
endif()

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

# The OpenAPI document as served: swagger-parser and Redocly's lint find no error or warning,
# and Redocly renders it (artifacts/api-reference.html). Then the server against it: every
# request gets a status, content type and body its operation documents, and the documented
# bounds and defaults are the ones enforced (the requests: artifacts/contract-requests.txt).
set(BLENDTILE_CONTRACT ${CMAKE_CURRENT_SOURCE_DIR}/contract/contract_test.sh)
add_test(NAME contract_tools
  COMMAND ${BLENDTILE_CONTRACT} install ${CMAKE_BINARY_DIR}/contract-test)
set_tests_properties(contract_tools PROPERTIES FIXTURES_SETUP contract_tools TIMEOUT 300)
add_test(NAME contract_openapi_valid
  COMMAND ${BLENDTILE_CONTRACT} validate ${CMAKE_BINARY_DIR}/contract-test
          $<TARGET_FILE:blendtile-server> ${CMAKE_BINARY_DIR}/artifacts)
set_tests_properties(contract_openapi_valid PROPERTIES FIXTURES_REQUIRED contract_tools TIMEOUT 120)
add_test(NAME contract_server
  COMMAND ${BLENDTILE_CONTRACT} contract ${CMAKE_BINARY_DIR}/contract-test
          $<TARGET_FILE:blendtile-server> ${BLENDTILE_TESTDATA_DIR} ${CMAKE_BINARY_DIR}/artifacts)
set_tests_properties(contract_server PROPERTIES FIXTURES_REQUIRED "contract_tools;testdata"
  TIMEOUT 300)
# The same for real with a container engine: both images, the README's first command on a bare
# Debian and the compose topology (scripts/docker-test.sh). Some 20 minutes on 2 cores, so
# scripts/test.sh leaves the label out and .ci/run calls the script itself once: `ctest -L docker`.
add_test(NAME docker COMMAND ${PROJECT_SOURCE_DIR}/scripts/docker-test.sh)
set_tests_properties(docker PROPERTIES LABELS docker SKIP_RETURN_CODE 77 TIMEOUT 3600 RUN_SERIAL TRUE)
