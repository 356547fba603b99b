# hil/view: darwin-view, a browser view of a run (hil/view/README.md). Library darwin_view (the logs and
# the server) and the tool. Depends on the C++ standard library, Boost (header-only Beast / Asio) and
# Threads; never on sim/ or controller/ code. The page (web/) is bundled by npm + esbuild into the build
# tree by the target darwin-view-web (web/CMakeLists.txt); without node it is skipped with a message.
add_library(darwin_view STATIC src/log_table.cpp src/view_server.cpp)
target_include_directories(darwin_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_view PRIVATE Boost::boost Threads::Threads)
target_compile_features(darwin_view PUBLIC cxx_std_20)

add_subdirectory(web)

add_executable(darwin-view tools/darwin_view.cpp)
target_link_libraries(darwin-view PRIVATE darwin_view)
target_compile_definitions(darwin-view PRIVATE DARWIN_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
                                               DARWIN_VIEW_WEB_DIR="${DARWIN_VIEW_WEB_DIR}")
if(TARGET darwin-view-web)
  add_dependencies(darwin-view darwin-view-web)
endif()
