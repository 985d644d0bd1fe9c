# shade-view: the interactive viewer (docs/viewer.md). Built only when GLFW, OpenGL and Dear ImGui
# are found (Debian: libglfw3-dev, libimgui-dev); the library and the CLI never depend on them.
# Dear ImGui's GLFW and OpenGL 3 backends are compiled from the copies Debian's libimgui-dev ships.
find_package(glfw3 3.3 QUIET)
find_package(OpenGL QUIET)
find_package(nlohmann_json 3 QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IMGUI QUIET imgui)
endif()
set(SHADE_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
    "folder with Dear ImGui's imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
find_path(SHADE_IMGUI_BACKEND_HEADERS imgui_impl_glfw.h PATHS ${IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends NO_DEFAULT_PATH)

set(_missing "")
foreach(_need glfw3_FOUND OPENGL_FOUND nlohmann_json_FOUND IMGUI_FOUND SHADE_IMGUI_BACKEND_HEADERS)
  if(NOT ${_need})
    list(APPEND _missing ${_need})
  endif()
endforeach()
if(NOT EXISTS ${SHADE_IMGUI_BACKENDS}/imgui_impl_glfw.cpp OR NOT EXISTS ${SHADE_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
  list(APPEND _missing "ImGui backend sources in ${SHADE_IMGUI_BACKENDS}")
endif()
if(_missing)
  message(STATUS "shade-view (the viewer) is not built: missing ${_missing} (install libglfw3-dev libimgui-dev: scripts/install-deps.sh)")
  set(SHADE_VIEWER_BUILT OFF PARENT_SCOPE)
  return()
endif()
set(SHADE_VIEWER_BUILT ON PARENT_SCOPE)

add_library(shade_imgui_backends STATIC ${SHADE_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
                                        ${SHADE_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
target_include_directories(shade_imgui_backends SYSTEM PUBLIC ${IMGUI_INCLUDE_DIRS} ${SHADE_IMGUI_BACKEND_HEADERS})
target_link_libraries(shade_imgui_backends PUBLIC ${IMGUI_LINK_LIBRARIES} glfw OpenGL::GL ${CMAKE_DL_LIBS})

# The viewer's core (scene and edits, render worker, scripts): no window, tested on its own.
add_library(shade_view_core STATIC session.cpp worker.cpp script.cpp camera.cpp)
target_include_directories(shade_view_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(shade_view_core PRIVATE ${SHADE_WARNINGS})
target_link_libraries(shade_view_core PUBLIC shade::shade nlohmann_json::nlohmann_json)

add_executable(shade_view main.cpp)
set_target_properties(shade_view PROPERTIES OUTPUT_NAME shade-view RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(shade_view PRIVATE ${SHADE_WARNINGS})
target_link_libraries(shade_view PRIVATE shade_view_core shade_imgui_backends CLI11::CLI11)
install(TARGETS shade_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
