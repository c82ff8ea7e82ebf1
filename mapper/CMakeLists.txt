# The offline toolkit. Its algorithms become library longmap_mapper as they land; cli/ is the
# `longmap` command, a dispatcher plus one file per subcommand.
add_subdirectory(cli)
