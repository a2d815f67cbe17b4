# Writes OUT with the current `git describe --always --tags`, plus "-dirty" when
# tracked files outside results/ differ from the commit; rewrites it only when
# the text changes so an unchanged tree does not trigger rebuilds.
# results/ is excluded because a sweep rewrites its tables and fits while the
# code stays at the commit: a binary built mid-sweep is not "dirty" code.
execute_process(COMMAND git describe --always --tags
                WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE RC)
if(NOT RC EQUAL 0 OR DESCRIBE STREQUAL "")
  set(DESCRIBE "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no -- . ":(exclude)results"
                  WORKING_DIRECTORY ${SRC}
                  OUTPUT_VARIABLE CHANGES OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE RC_STATUS)
  if(NOT RC_STATUS EQUAL 0 OR NOT CHANGES STREQUAL "")
    set(DESCRIBE "${DESCRIBE}-dirty")
  endif()
endif()
set(TEXT "#pragma once\nnamespace dst {\ninline constexpr const char* kGitDescribe = \"${DESCRIBE}\";\n}\n")
include(${CMAKE_CURRENT_LIST_DIR}/write_if_changed.cmake)
dst_write_if_changed(${OUT} "${TEXT}")
