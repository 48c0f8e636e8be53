# midsize::web — the monitor's page, plain HTML/JS/CSS embedded in the
# binaries that serve it (midsize-server, midsize-replay play).
set(web_files
  "/|/index.html=${CMAKE_CURRENT_SOURCE_DIR}/index.html=html"
  "/monitor.js=${CMAKE_CURRENT_SOURCE_DIR}/monitor.js=js"
  "/monitor.css=${CMAKE_CURRENT_SOURCE_DIR}/monitor.css=css")
string(REPLACE ";" "^" web_files_joined "${web_files}")  # one argument for the script
set(web_generated ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp)
add_custom_command(OUTPUT ${web_generated}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${web_files_joined}" -DOUT=${web_generated}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake ${CMAKE_CURRENT_SOURCE_DIR}/index.html
    ${CMAKE_CURRENT_SOURCE_DIR}/monitor.js ${CMAKE_CURRENT_SOURCE_DIR}/monitor.css
  COMMENT "embedding the monitor's page" VERBATIM)
add_library(midsize_web ${web_generated})
add_library(midsize::web ALIAS midsize_web)
target_include_directories(midsize_web PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(midsize_web PUBLIC midsize::net)

midsize_install_library(midsize_web)
