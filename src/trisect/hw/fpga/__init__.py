"""The FPGA flow (docs/fpga.md): Yosys `synth_ecp5` and nextpnr-ecp5 place and route of the
intersection unit and the traversal node step on a Lattice ECP5 LFE5U-85F, over several
placer seeds; utilization, routed Fmax, critical path, bitstream; post-synthesis simulation
of the ECP5 netlist with the co-simulation harness."""
