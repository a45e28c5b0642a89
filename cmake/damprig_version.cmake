# Script mode (cmake -P), run at every build: writes version.cpp with the commit the sources are at
# now, and "-dirty" when tracked files differ from it. A commit taken once at configure time went
# stale after the next commit and an incremental build, and the results named the wrong code.
# configure_file rewrites the file only when its text changes, so an unchanged tree rebuilds nothing.
# In: SOURCE_DIR, TEMPLATE, OUTPUT, PROJECT_VERSION.
set(DAMPRIG_GIT_COMMIT "unknown")
execute_process(COMMAND git rev-parse HEAD
  WORKING_DIRECTORY "${SOURCE_DIR}"
  OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE
  RESULT_VARIABLE _result ERROR_QUIET)
if(_result EQUAL 0 AND NOT _commit STREQUAL "")
  set(DAMPRIG_GIT_COMMIT "${_commit}")
  execute_process(COMMAND git status --porcelain --untracked-files=no
    WORKING_DIRECTORY "${SOURCE_DIR}"
    OUTPUT_VARIABLE _changes OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _result ERROR_QUIET)
  if(_result EQUAL 0 AND NOT _changes STREQUAL "")
    string(APPEND DAMPRIG_GIT_COMMIT "-dirty")
  endif()
endif()
configure_file("${TEMPLATE}" "${OUTPUT}" @ONLY)
