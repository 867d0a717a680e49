creepdem_add_plugin(linear SOURCES linear.cpp)
# compute_lanes is also compiled for AVX2 (CREEPDEM_LANES_CLONES): without contraction into fused multiply-adds it
# gives compute's bits; without errno and traps its square roots and selections vectorise.
set_source_files_properties(linear.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
