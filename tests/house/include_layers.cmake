# The house's arrows (README "Layout", issue 18): every #include "engine/…", "strategies/…" or
# "server/…" in engine/, strategies/ and server/ points down. Each folder has a rank; a file may
# include its own folder and folders of a lower rank only. Run as
#   cmake -DROOT=<source dir> -P include_layers.cmake
# and fails listing every include that points up or sideways.
set(ranks
  engine/core 0 engine/physics 1 engine/robot 2 engine/planner 3 engine/world 4
  engine/perception 5 engine/match 6 strategies 7
  server/app 8 server/auth 8 server/hub 8 server/store 9 server/api 10 server/service 11
  server/cli 12 server/ws 12 server/http 13 server 14)
function(rank_of folder out)
  list(FIND ranks "${folder}" i)
  if(i EQUAL -1)
    set(${out} -1 PARENT_SCOPE)
  else()
    math(EXPR j "${i} + 1")
    list(GET ranks ${j} r)
    set(${out} ${r} PARENT_SCOPE)
  endif()
endfunction()
# The folder a path names: engine/<x>, strategies, server/<x> or server (its top-level files).
function(folder_of path out)
  if(path MATCHES "^(engine/[a-z_]+)/")
    set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
  elseif(path MATCHES "^strategies/")
    set(${out} strategies PARENT_SCOPE)
  elseif(path MATCHES "^(server/[a-z_]+)/")
    set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
  elseif(path MATCHES "^server/")
    set(${out} server PARENT_SCOPE)
  else()
    set(${out} "" PARENT_SCOPE)
  endif()
endfunction()

file(GLOB_RECURSE sources RELATIVE "${ROOT}"
  "${ROOT}/engine/*.hpp" "${ROOT}/engine/*.cpp" "${ROOT}/strategies/*.hpp"
  "${ROOT}/strategies/*.cpp" "${ROOT}/server/*.hpp" "${ROOT}/server/*.cpp")
set(bad "")
set(checked 0)
foreach(source IN LISTS sources)
  folder_of("${source}" from)
  rank_of("${from}" from_rank)
  if(from_rank EQUAL -1)
    string(APPEND bad "\n  ${source}: its folder ${from} has no rank in tests/house/include_layers.cmake")
    continue()
  endif()
  file(STRINGS "${ROOT}/${source}" lines REGEX "^#include \"(engine|strategies|server)/")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" target "${line}")
    folder_of("${target}" to)
    rank_of("${to}" to_rank)
    math(EXPR checked "${checked} + 1")
    if(NOT to STREQUAL from AND (to_rank EQUAL -1 OR NOT to_rank LESS from_rank))
      string(APPEND bad "\n  ${source} (${from}, rank ${from_rank}) includes ${target} (${to}, rank ${to_rank})")
    endif()
  endforeach()
endforeach()
if(checked LESS 100)
  message(FATAL_ERROR "include_layers: only ${checked} includes found under ${ROOT}: wrong ROOT?")
endif()
if(bad)
  message(FATAL_ERROR "include_layers: includes that do not point down:${bad}")
endif()
message(STATUS "include_layers: ${checked} includes, all pointing down")
