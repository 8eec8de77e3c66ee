# libFuzzer targets (clang only): configure a separate tree with
#   CC=clang CXX=clang++ cmake -B build-fuzz -DBLENDTILE_BUILD_FUZZ=ON -DBLENDTILE_SANITIZE=address
# scripts/fuzz.sh does that and runs each target for a given time. Every library in the tree is
# built with -fsanitize=fuzzer-no-link (see the top-level CMakeLists.txt) so coverage reaches it.
foreach(target recipe_fuzzer query_fuzzer shade_fuzzer decode_fuzzer hinted_deflate_fuzzer)
  add_executable(${target} ${target}.cc)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(recipe_fuzzer PRIVATE blendtile_recipe)
target_link_libraries(query_fuzzer PRIVATE blendtile_api)
target_link_libraries(shade_fuzzer PRIVATE blendtile_api)
target_link_libraries(decode_fuzzer PRIVATE blendtile_io)
# The deflater is internal to the I/O library: its header is in io/src, zlib is the reference.
target_include_directories(hinted_deflate_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
target_link_libraries(hinted_deflate_fuzzer PRIVATE blendtile_io ZLIB::ZLIB)

# The seed corpora run once each as a test: every checked-in input (and every regression input
# added for a fixed finding) must pass.
foreach(target recipe_fuzzer query_fuzzer shade_fuzzer decode_fuzzer hinted_deflate_fuzzer)
  string(REPLACE "_fuzzer" "" corpus ${target})
  add_test(NAME fuzz_corpus_${corpus}
    COMMAND ${target} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(fuzz_corpus_${corpus} PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endforeach()
