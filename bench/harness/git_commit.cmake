# Writes OUT (a header defining BOXWOOD_GIT_COMMIT) from `git rev-parse` and `git status` of
# SOURCE_DIR. Run at every build (add_custom_target in CMakeLists.txt); the header is replaced
# only when its text changes, so report.cpp recompiles only after a commit or a change of state.
set(commit "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --short=12 HEAD
                  WORKING_DIRECTORY "${SOURCE_DIR}" OUTPUT_VARIABLE head
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE head_status)
  if(head_status EQUAL 0 AND head)
    set(commit "${head}")
    # --no-optional-locks: a build must not take .git/index.lock from a concurrent git command.
    execute_process(COMMAND "${GIT_EXECUTABLE}" --no-optional-locks status --porcelain --untracked-files=no
                    WORKING_DIRECTORY "${SOURCE_DIR}" OUTPUT_VARIABLE dirty ERROR_QUIET
                    RESULT_VARIABLE status_status)
    if(NOT status_status EQUAL 0)
      set(commit "${head}-unknown-state")
    elseif(dirty)
      set(commit "${head}-dirty")
    endif()
  endif()
endif()
file(WRITE "${OUT}.tmp" "#define BOXWOOD_GIT_COMMIT \"${commit}\"\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
