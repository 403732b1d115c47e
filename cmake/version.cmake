# Writes segue_version.h (SEGUE_VERSION_STRING: "0.1.0 (git 1a2b3c4)", "-dirty" for uncommitted
# changes) at build time, so `segue --version` names the commit it was built from. Rewrites the
# header only when the string changes. Run as: cmake -DVERSION=.. -DSOURCE_DIR=.. -DOUT=.. -P version.cmake
set(v "${VERSION}")
find_program(GIT git)
if(GIT AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT} -C "${SOURCE_DIR}" describe --always --dirty --abbrev=7 --match "v*"
                  OUTPUT_VARIABLE rev OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
  if(NOT failed AND rev)
    set(v "${VERSION} (git ${rev})")
  endif()
endif()
set(text "#pragma once\n#define SEGUE_VERSION_STRING \"${v}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE "${OUT}" "${text}")
endif()
