# Shared by the asset embedders (src/report/embed.cmake, src/monitor/embed_assets.cmake),
# run with `cmake -P`: turns a file into a C++ byte-array initialiser, and writes a
# generated source only when its content changed (so dependants do not rebuild).

# lyapcert_embed_bytes(<path> <bytes_var> <size_var> <per_line>)
function(lyapcert_embed_bytes path bytes_var size_var per_line)
  file(READ "${path}" hex HEX)
  string(LENGTH "${hex}" hex_length)
  math(EXPR size "${hex_length} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(REGEX REPLACE "((0x[0-9a-f][0-9a-f],){${per_line}})" "\\1\n" bytes "${bytes}")
  set(${bytes_var} "${bytes}" PARENT_SCOPE)
  set(${size_var} "${size}" PARENT_SCOPE)
endfunction()

# lyapcert_write_if_changed(<path> <content>)
function(lyapcert_write_if_changed path content)
  if(EXISTS "${path}")
    file(READ "${path}" previous)
    if(previous STREQUAL content)
      return()
    endif()
  endif()
  file(WRITE "${path}" "${content}")
endfunction()
