# libFuzzer harnesses (clang only): configure with the "fuzz" preset.
foreach(name fuzz_scene fuzz_obj fuzz_mesh fuzz_export fuzz_photometry)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE radsim_meshing radsim_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
