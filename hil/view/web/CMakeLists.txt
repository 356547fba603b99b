# darwin-view's page, built from npm packages (three, urdf-loader, uplot; esbuild; puppeteer-core for the
# tests), all pinned in package-lock.json. The two files are copied into the build tree and `npm ci` runs
# there, so node_modules never lands in the source tree; build.mjs (esbuild) then writes dist/ here, which
# darwin-view serves (DARWIN_VIEW_WEB_DIR). Without node and npm the page is not built: configure says so,
# and darwin-view serves a page (and prints a line) saying so.
set(DARWIN_VIEW_WEB_DIR ${CMAKE_CURRENT_BINARY_DIR}/dist CACHE INTERNAL "darwin-view page bundle")
set(DARWIN_VIEW_NODE_MODULES ${CMAKE_CURRENT_BINARY_DIR}/node_modules CACHE INTERNAL "darwin-view npm packages")

find_program(DARWIN_NODE node)
find_program(DARWIN_NPM npm)
if(DARWIN_NODE)
  execute_process(COMMAND ${DARWIN_NODE} --version OUTPUT_VARIABLE node_version OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(REGEX REPLACE "^v([0-9]+).*" "\\1" node_major "${node_version}")
endif()
if(NOT DARWIN_NODE OR NOT DARWIN_NPM OR node_major LESS 18)
  message(WARNING "darwin-view: node >= 18 and npm not found (node: '${DARWIN_NODE}' ${node_version}, npm: '${DARWIN_NPM}'): "
                  "the page is not built and its browser tests are skipped; darwin-view will say so. "
                  "Run ./.ci/install-deps (Debian nodejs npm chromium), then configure again.")
  set(DARWIN_VIEW_HAVE_WEB OFF CACHE INTERNAL "")
  return()
endif()
set(DARWIN_VIEW_HAVE_WEB ON CACHE INTERNAL "")

set(here ${CMAKE_CURRENT_SOURCE_DIR})
set(out ${CMAKE_CURRENT_BINARY_DIR})
add_custom_command(
  OUTPUT ${out}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${here}/package.json ${here}/package-lock.json ${out}
  COMMAND ${DARWIN_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${out}/npm-ci.stamp
  DEPENDS ${here}/package.json ${here}/package-lock.json
  WORKING_DIRECTORY ${out}
  COMMENT "darwin-view: npm ci (three, urdf-loader, uplot, esbuild, puppeteer-core)"
  VERBATIM)
file(GLOB web_sources CONFIGURE_DEPENDS ${here}/src/*)
add_custom_command(
  OUTPUT ${out}/dist/app.js ${out}/dist/app.css ${out}/dist/index.html
  COMMAND ${DARWIN_NODE} ${here}/build.mjs --modules ${out}/node_modules --out ${out}/dist
  DEPENDS ${out}/npm-ci.stamp ${here}/build.mjs ${web_sources}
  WORKING_DIRECTORY ${out}
  COMMENT "darwin-view: bundling the page (esbuild)"
  VERBATIM)
add_custom_target(darwin-view-web ALL DEPENDS ${out}/dist/app.js ${out}/dist/app.css ${out}/dist/index.html)
