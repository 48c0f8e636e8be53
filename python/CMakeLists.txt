# midsize's Python client package (docs/python.md): python/midsize/ as
# written, plus the generated messages of every .proto in midsize/v1/,
# assembled in BUILD/python/ (PYTHONPATH for programs run from the build)
# and installed into PREFIX/lib/python3/dist-packages/.
set(py_out ${PROJECT_BINARY_DIR}/python)
set(py_protos midsize log team)
set(py_generated)
foreach(name IN LISTS py_protos)
  list(APPEND py_generated ${py_out}/midsize/v1/${name}_pb2.py)
endforeach()
add_custom_command(OUTPUT ${py_generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${py_out}
  COMMAND ${Protobuf_PROTOC_EXECUTABLE} --python_out=${py_out} -I ${PROJECT_SOURCE_DIR}/proto
    ${PROJECT_SOURCE_DIR}/proto/midsize/v1/midsize.proto ${PROJECT_SOURCE_DIR}/proto/midsize/v1/log.proto
    ${PROJECT_SOURCE_DIR}/proto/midsize/v1/team.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/proto/midsize/v1/midsize.proto ${PROJECT_SOURCE_DIR}/proto/midsize/v1/log.proto
    ${PROJECT_SOURCE_DIR}/proto/midsize/v1/team.proto
  COMMENT "generating the Python messages" VERBATIM)
set(MIDSIZE_VERSION ${PROJECT_VERSION})
configure_file(midsize/__init__.py ${py_out}/midsize/__init__.py @ONLY)
configure_file(midsize/client.py ${py_out}/midsize/client.py COPYONLY)
configure_file(midsize/v1/__init__.py ${py_out}/midsize/v1/__init__.py COPYONLY)
add_custom_target(midsize_python ALL DEPENDS ${py_generated})

install(DIRECTORY ${py_out}/midsize DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
  PATTERN "__pycache__" EXCLUDE)
install(PROGRAMS examples/bot.py examples/observer.py DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/python)
