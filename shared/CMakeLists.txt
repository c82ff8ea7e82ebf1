# Libraries shared by longmapd and the longmap toolkit, in dependency order (DESIGN.md):
# core <- sensors <- io, sim, features <- vio, map <- loc <- eval; shared/sim's second library,
# longmap_sim_loc (synthetic localization maps), sits above loc.
add_subdirectory(core)
add_subdirectory(sensors)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(features)
add_subdirectory(vio)
add_subdirectory(map)
add_subdirectory(loc)
add_subdirectory(eval)
