# Writes OUT with the current `git describe --always --dirty`; rewrites it only
# when the text changes so an unchanged tree does not trigger rebuilds.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE RC)
if(NOT RC EQUAL 0 OR DESCRIBE STREQUAL "")
  set(DESCRIBE "unknown")
endif()
set(TEXT "#pragma once\nnamespace dst {\ninline constexpr const char* kGitDescribe = \"${DESCRIBE}\";\n}\n")
if(EXISTS ${OUT})
  file(READ ${OUT} OLD)
else()
  set(OLD "")
endif()
if(NOT OLD STREQUAL TEXT)
  file(WRITE ${OUT} "${TEXT}")
endif()
