# SEGREFINE_PORTABLE: the module for the official Blender builds (their bundled Python 3.11, on any x86-64 glibc
# distribution since glibc 2.17). libstdc++ and libgcc are linked in with their symbols hidden (so they neither clash
# with nor interpose on a libstdc++ Blender loads), native/portable/glibc_compat.cpp binds the references newer than
# glibc 2.17 to older versions, and the module looks for GMP next to itself first: Debian's libgmp.a is not
# position-independent, so the package bundles libgmp.so.10 (scripts/release.sh).
option(SEGREFINE_PORTABLE "Build the module for other glibc distributions (the release package)" OFF)

function(segrefine_make_portable target)
  if(NOT SEGREFINE_PORTABLE)
    return()
  endif()
  set(compat ${PROJECT_SOURCE_DIR}/native/portable/glibc_compat.cpp)
  target_sources(${target} PRIVATE ${compat})
  # Its .symver directives are top-level asm, which link-time optimisation drops.
  set_source_files_properties(${compat} PROPERTIES COMPILE_OPTIONS -fno-lto)
  target_link_options(${target} PRIVATE -static-libstdc++ LINKER:--exclude-libs,ALL
    LINKER:--wrap=exp,--wrap=log,--wrap=pow,--wrap=stat,--wrap=lstat,--wrap=fstat64,--wrap=pthread_once
    LINKER:--wrap=arc4random)
  target_link_libraries(${target} PRIVATE -Wl,--push-state,--no-as-needed -l:libpthread.so.0 -Wl,--pop-state)
  set_target_properties(${target} PROPERTIES BUILD_RPATH "\$ORIGIN")
endfunction()
