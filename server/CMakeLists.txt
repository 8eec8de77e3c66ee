# The server: caches, store, admission, metrics, lifecycle. A library, so tests use its parts.
add_library(blendtile_server
  src/connection_stream.cc
  src/generation_gate.cc
  src/http_server.cc
  src/request_id.cc
  src/request_deadlines.cc
  src/request_metrics.cc
  src/request_waiter.cc
  src/server.cc
  src/store.cc
  src/tile_service.cc)
target_include_directories(blendtile_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(blendtile_server PUBLIC blendtile_api spdlog::spdlog)

add_executable(blendtile-server src/main.cc)
target_link_libraries(blendtile-server PRIVATE blendtile_server CLI11::CLI11)
