# bridge/draco - Draco (libdraco-dev; config package 'draco', target
# draco::draco).  Target cg_draco: decoding .drc files and glTF
# KHR_draco_mesh_compression primitives (cg_draco.h), which cli.c hands to
# the readers as cg_read_options.draco_decode.  Linked by every command
# through cg_cli (cg_bridge).
find_package(draco CONFIG QUIET)
if(draco_FOUND AND TARGET draco::draco)
  set(CG_HAVE_DRACO 1)
else()
  set(CG_HAVE_DRACO 0)
endif()
cg_bridge_note(Draco CG_HAVE_DRACO)
if(NOT CG_HAVE_DRACO)
  message(STATUS "cg bridge: cg_draco not built (apt-get install libdraco-dev): .drc and Draco-compressed glTF refused")
  return()
endif()

add_library(cg_draco STATIC cg_draco.cpp)
cg_bridge_library(cg_draco)
target_link_libraries(cg_draco PRIVATE draco::draco)
target_compile_definitions(cg_draco PUBLIC CG_HAVE_DRACO=1)
