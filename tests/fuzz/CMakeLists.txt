# libFuzzer target (only with -DIPSIM_FUZZ=ON and clang; see README.md).
add_executable(fuzz_netlist fuzz_netlist.c)
target_link_libraries(fuzz_netlist PRIVATE ipsimcore)
target_link_options(fuzz_netlist PRIVATE -fsanitize=fuzzer)
