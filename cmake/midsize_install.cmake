# What `cmake --install` puts where, and the CMake package a user's own bot
# finds with find_package(midsize) (docs/install.md):
#   bin/                      the programs
#   lib/, include/            the libraries (static) and their public headers
#   lib/cmake/midsize/        midsizeConfig.cmake, the targets midsize::<folder>
#   share/midsize/config/     fields, robot types, matches, learned models
#   share/doc/midsize/        the docs
#   lib/python3/dist-packages/midsize/   the Python client package
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Each library folder calls this for its targets: exported as midsize::<name>,
# its public headers installed with it.
function(midsize_install_library)
  foreach(target IN LISTS ARGN)
    string(REGEX REPLACE "^midsize_" "" name ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
    target_include_directories(${target} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    install(TARGETS ${target} EXPORT midsizeTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  endforeach()
  foreach(dir include testing/include)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/midsize)
      install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    endif()
  endforeach()
endfunction()

# Every program of the project is installed into bin/.
function(midsize_install_programs)
  install(TARGETS ${ARGN} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
