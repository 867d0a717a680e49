# bench/: the Hooke-box benchmark needs nothing built here. The driver is a library function
# (core/src/bench_hooke_box.cpp, run by `creepdem bench hooke-box` and tests/test_bench_hooke_box.cpp),
# the comparison with LAMMPS is bench/run_compare.sh, and data/hooke_box_packing.txt is the start file.
