# Reader bounds (docs/data.md): no input grows memory without bound or
# crashes the reader; each is an exit-2 message naming the file and line.
# The runs are capped at 1 GB of address space (not under the sanitizers,
# whose shadow memory needs more), so a regression fails instead of
# swapping the machine.
set(_reader_out ${CMAKE_BINARY_DIR}/cli-out/reader)
file(MAKE_DIRECTORY ${_reader_out})
if(LYAPCERT_SANITIZE)
  set(_capped ${_cli})
else()
  set(_capped sh -c "ulimit -v 1000000 && exec \"$0\" \"$@\"" ${_cli})
endif()
set(_cols --reference x_ref --state x)

# /dev/zero: NUL bytes are binary data, found in the first block.
add_test(NAME cli.reader.dev_zero
  COMMAND ${_case} --exit 2 --stderr "/dev/zero:1: NUL byte" --absent ${_reader_out}/zero.json
          -- ${_capped} certify /dev/zero ${_cols} --json ${_reader_out}/zero.json)
# An endless generated stream without a line break, through a pipe.
add_test(NAME cli.reader.endless_line
  COMMAND ${_case} --exit 2 --stderr "/dev/stdin:1: line longer than 1048576 bytes"
          -- sh -c "yes abcdefgh | tr -d '[:space:]' | \"$0\" \"$@\"" ${_capped} certify /dev/stdin ${_cols})
# A log extended to 64 GiB apparent size (sparse): the reader used to
# reserve rows for the apparent size (std::bad_alloc); now it reads the rows
# and stops at the first NUL of the hole.
add_test(NAME cli.reader.sparse_setup
  COMMAND sh -c "cp \"$0\" \"$1\" && truncate -s 64G \"$1\""
          ${_suite}/stable_1axis.csv ${_reader_out}/sparse.csv)
add_test(NAME cli.reader.sparse_cleanup COMMAND ${CMAKE_COMMAND} -E rm -f ${_reader_out}/sparse.csv)
set_tests_properties(cli.reader.sparse_setup PROPERTIES FIXTURES_SETUP sparse_csv)
set_tests_properties(cli.reader.sparse_cleanup PROPERTIES FIXTURES_CLEANUP sparse_csv)
add_test(NAME cli.reader.sparse
  COMMAND ${_case} --exit 2 --stderr "sparse.csv:2003: NUL byte" --absent ${_reader_out}/sparse.json
          -- ${_capped} certify ${_reader_out}/sparse.csv ${_cols} --json ${_reader_out}/sparse.json)
set_tests_properties(cli.reader.sparse PROPERTIES FIXTURES_REQUIRED sparse_csv TIMEOUT 60)
# A cell beyond the cell bound, and a header of 10⁵ columns: the message
# names the first 20 only.
file(WRITE ${_reader_out}/long_cell.csv "time,x_ref,x\n0,0,1\n0.1,0,")
file(APPEND ${_reader_out}/long_cell.csv "1111111111111111111111111111111111111111111111111111111111111111")
foreach(i RANGE 6)
  file(READ ${_reader_out}/long_cell.csv _content)
  string(REGEX MATCH "[1]+$" _tail "${_content}")
  file(APPEND ${_reader_out}/long_cell.csv "${_tail}")
endforeach()
file(APPEND ${_reader_out}/long_cell.csv "\n")
add_test(NAME cli.reader.long_cell
  COMMAND ${_case} --exit 2 --stderr "long_cell.csv:3, column 'x': cell of 8192 bytes, longer than 4096"
          -- ${_cli} certify ${_reader_out}/long_cell.csv ${_cols})
add_test(NAME cli.reader.wide_header
  COMMAND ${_case} --exit 2 --stderr "no time column found .*; available columns: 'c0', .*'c19' and 99980 more\n$"
          -- sh -c "python3 -c \"print(','.join('c%d' % i for i in range(100000)))\" | \"$0\" \"$@\""
             ${_cli} certify /dev/stdin ${_cols})
# A FIFO nobody writes to: with --read-timeout, an error naming it after that
# time (without it the read waits, as for any pipe); a FIFO that is written
# to reads as a file.
add_test(NAME cli.reader.silent_fifo
  COMMAND ${_case} --exit 2 --stderr "silent.fifo:1: nothing to read for 0.5 s \\(read_timeout\\)"
          --absent ${_reader_out}/fifo.json
          -- sh -c "rm -f \"$1\" && mkfifo \"$1\" && exec \"$0\" certify \"$1\" --reference x_ref --state x --read-timeout 0.5 --json \"$2\""
             ${_cli} ${_reader_out}/silent.fifo ${_reader_out}/fifo.json)
add_test(NAME cli.reader.written_fifo
  COMMAND ${_case} --exit 0
          -- sh -c "rm -f \"$1\" && mkfifo \"$1\" && (cat \"$2\" > \"$1\" &) && exec \"$0\" certify \"$1\" --reference x_ref --state x --read-timeout 5 --quiet"
             ${_cli} ${_reader_out}/written.fifo ${_suite}/stable_1axis.csv)
set_tests_properties(cli.reader.silent_fifo cli.reader.written_fifo PROPERTIES TIMEOUT 60)
