add_executable(blendtile main.cc cli.cc)
target_link_libraries(blendtile PRIVATE blendtile_io blendtile_recipe CLI11::CLI11)
