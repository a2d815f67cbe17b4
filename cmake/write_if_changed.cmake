# dst_write_if_changed(PATH TEXT): writes TEXT to PATH only when PATH does not
# already hold it, so a generated source that did not change keeps its time stamp
# and nothing that includes it is rebuilt. Included by the -P scripts that
# generate sources (embed_schemas, fitter_source_hash, git_version).
function(dst_write_if_changed PATH TEXT)
  if(EXISTS ${PATH})
    file(READ ${PATH} OLD)
  else()
    set(OLD "")
  endif()
  if(NOT OLD STREQUAL TEXT)
    file(WRITE ${PATH} "${TEXT}")
  endif()
endfunction()
