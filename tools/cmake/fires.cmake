# Helpers shared by every folder of the project.

# Adds every immediate subfolder of DIR that has a CMakeLists.txt, in sorted order.
function(fires_add_subdirectories dir)
  file(GLOB children LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()

# fires_doctest(NAME SOURCES... [LIBS ...] [LABELS ...] [TIMEOUT s])
# A doctest executable registered as one CTest test (built into build/bin/tests).
function(fires_doctest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE fires_test_main ${T_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "FIRES_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FIRES_SOURCE_DIR=${CMAKE_SOURCE_DIR};FIRES_SHARED_DIR=${FIRES_SHARED_DIR}")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# Where the shared real meshes and the thesis live (tests skip with a message when absent).
if(NOT FIRES_SHARED_DIR)
  if(DEFINED ENV{FIRES_SHARED_DIR})
    set(FIRES_SHARED_DIR $ENV{FIRES_SHARED_DIR})
  elseif(EXISTS ${CMAKE_SOURCE_DIR}/../shared/meshes)
    get_filename_component(FIRES_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
  elseif(EXISTS /work/shared/meshes)
    set(FIRES_SHARED_DIR /work/shared)
  else()
    set(FIRES_SHARED_DIR "")
  endif()
endif()
message(STATUS "FIRES shared data: ${FIRES_SHARED_DIR}")
