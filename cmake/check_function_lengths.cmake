# cmake -DN3DMM_SOURCE_DIR=<tree> -DN3DMM_CTAGS=<universal-ctags> [-DN3DMM_LONG_FUNCTIONS=<list>]
#       -P check_function_lengths.cmake
# Fails naming each function of model/, ui/ and app/ longer than 80 lines (signature to closing brace, as
# universal-ctags measures them) that the list (default cmake/long_functions.txt) does not name, and each
# listed function that is no longer that long, so that the list only ever shrinks.
cmake_minimum_required(VERSION 3.22)
set(limit 80)
if(NOT N3DMM_CTAGS OR NOT EXISTS "${N3DMM_CTAGS}")
  message(FATAL_ERROR "universal-ctags not found (scripts/install-deps.sh installs it)")
endif()
set(folders "")
foreach(folder model ui app)
  if(IS_DIRECTORY ${N3DMM_SOURCE_DIR}/${folder})
    list(APPEND folders ${folder})
  endif()
endforeach()
execute_process(
  COMMAND ${N3DMM_CTAGS} --languages=C++ --kinds-C++=f --fields=+ne -x "--_xformat=%{end} %{line} %F %N"
    -R ${folders}
  WORKING_DIRECTORY ${N3DMM_SOURCE_DIR} OUTPUT_VARIABLE tags RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${N3DMM_CTAGS} failed (${status})")
endif()

# "file function" per line; # starts a comment.
if(NOT N3DMM_LONG_FUNCTIONS)
  set(N3DMM_LONG_FUNCTIONS ${CMAKE_CURRENT_LIST_DIR}/long_functions.txt)
endif()
file(STRINGS ${N3DMM_LONG_FUNCTIONS} listed REGEX "^[^#]")
set(problems "")
set(stillLong "")
string(REGEX MATCHALL "[^\n]+" lines "${tags}")
foreach(line IN LISTS lines)
  if(NOT line MATCHES "^([0-9]+) ([0-9]+) ([^ ]+) (.+)$")
    continue()  # a declaration without a body has no end line
  endif()
  math(EXPR length "${CMAKE_MATCH_1} - ${CMAKE_MATCH_2} + 1")
  set(function "${CMAKE_MATCH_3} ${CMAKE_MATCH_4}")
  if(length GREATER limit)
    if(function IN_LIST listed)
      list(APPEND stillLong "${function}")
    else()
      string(APPEND problems
        "  ${CMAKE_MATCH_3}:${CMAKE_MATCH_2}: ${CMAKE_MATCH_4} has ${length} lines (at most ${limit})\n")
    endif()
  endif()
endforeach()
foreach(function IN LISTS listed)
  if(NOT function IN_LIST stillLong)
    string(APPEND problems "  ${function}: listed but no longer over ${limit} lines: remove it\n")
  endif()
endforeach()
if(NOT problems STREQUAL "")
  message(FATAL_ERROR "function lengths:\n${problems}")
endif()
list(LENGTH stillLong count)
message(STATUS "every function is at most ${limit} lines, except the ${count} listed in ${N3DMM_LONG_FUNCTIONS}")
