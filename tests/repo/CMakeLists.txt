# The repository stands on its own: no tracked file refers to a path outside it (the old reference
# folder, or an absolute path on one machine). no_outside_paths.sh says what it looks for.
add_test(NAME repo_no_outside_paths COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_outside_paths.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo_no_outside_paths_self_test COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_outside_paths.sh --self-test)
