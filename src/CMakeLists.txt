# One static library per module, in dependency order (see README "Layout").
foreach(module common cluster model scenario control sim cost certify tune assure problem report app cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
