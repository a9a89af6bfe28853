# docker/ cannot be built here (no Docker engine); this keeps it in step with the scripts.
add_test(NAME docker_runtime_deps
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_runtime_deps.sh $<TARGET_FILE:pingpong>
                 ${PROJECT_SOURCE_DIR})
