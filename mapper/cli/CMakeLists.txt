add_executable(longmap main.cc commands.cc)
target_link_libraries(longmap PRIVATE longmap::core CLI11::CLI11 nlohmann_json::nlohmann_json)
