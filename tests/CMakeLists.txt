# Unit tests: every tests/test_*.c is a program linked with the engine; it
# exits non-zero on failure.  Shell tests (tests/*.sh) get the build dir and
# source dir as arguments and may run ipsim, rawstat and ngspice; tests/lib.sh is
# the harness they source, not a test.
file(GLOB UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ipsimcore)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # every restart after a switching event is checked for F(t, y, y') = 0
  set_tests_properties(${name} PROPERTIES ENVIRONMENT IPSIM_CHECK=1)
endforeach()

file(GLOB SHELL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.sh)
list(REMOVE_ITEM SHELL_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/lib.sh)
foreach(src ${SHELL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${src} ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # exit 77: skipped, saying why (tests/python_reader.sh without numpy)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT IPSIM_CHECK=1 SKIP_RETURN_CODE 77)
endforeach()
