# The offline toolkit's algorithms as library longmap_mapper; cli/ is the `longmap` command, a
# dispatcher plus one file per subcommand.
longmap_add_library(mapper
  SOURCES join.cc keyframing.cc landmark_quality.cc triangulation.cc
  DEPS longmap::core longmap::sensors longmap::map)

add_subdirectory(cli)
