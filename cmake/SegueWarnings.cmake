# Warnings, sanitizers and asserts for every segue target.
function(segue_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
                                           -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 reports -Wrestrict false positives inside std::string concatenation (GCC PR 105329).
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(SEGUE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SEGUE_ASSERTS)
    # SEGUE_ASSERT on, and every std::vector / std::span / std::array subscript bounds-checked by
    # libstdc++ (the code indexes containers with ints directly: docs/architecture.md, Indices).
    target_compile_definitions(${target} PUBLIC SEGUE_ENABLE_ASSERTS _GLIBCXX_ASSERTIONS)
  endif()
  if(SEGUE_SANITIZE)
    target_compile_options(${target} PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
  if(SEGUE_FUZZ)
    # Coverage feedback from the parsers themselves, not only from the fuzz entry points: without it
    # libFuzzer mutates blind (about 80 edges instead of thousands).
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
