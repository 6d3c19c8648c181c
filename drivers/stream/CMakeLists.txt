# drivers/stream — line-oriented byte streams (files, TCP client/server, UDP) behind one
# LineSource interface; POSIX sockets only. See drivers/README.md.
navgraph_add_library(NAME stream
  SOURCES line_splitter.cpp url.cpp line_source.cpp replay.cpp checked_line.cpp
  INCLUDE_DIRS ${DRIVERS_INCLUDE})
